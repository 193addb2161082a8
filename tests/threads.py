"""Running one function in several threads at once, as two users of one folder would."""

import threading


def run_at_once(function, n_threads):
    """Call ``function()`` in ``n_threads`` threads started together.

    Returns
    -------
    results : list
        What each call returned (in the order they finished).
    errors : list of Exception
        What the calls raised.
    """
    results, errors = [], []

    def run():
        try:
            results.append(function())
        except Exception as err:  # noqa: BLE001 - returned to the test
            errors.append(err)

    threads = [threading.Thread(target=run) for _ in range(n_threads)]
    for thread in threads:
        thread.start()
    for thread in threads:
        thread.join()
    return results, errors
