"""Progress of long commands on stderr: steps with an ETA, and a heartbeat within a step.

A step that runs longer than :data:`HEARTBEAT` seconds says so every :data:`HEARTBEAT`
seconds, so no command is silent for longer (``--quiet`` turns all of it off).
"""

import contextlib
import sys
import threading
import time

#: Seconds between "still working" lines inside a long step.
HEARTBEAT = 8.0


class Progress:
    """Steps of a known count on a stream: a bar on a terminal, one line per step otherwise.

    Parameters
    ----------
    n_steps : int
        Number of steps.
    stream : file-like, default=None
        Where to write; stderr by default.
    enabled : bool, default=True
        False writes nothing.
    heartbeat : float, default=HEARTBEAT
        Seconds between the lines of :meth:`working`.
    """

    def __init__(self, n_steps, stream=None, enabled=True, heartbeat=HEARTBEAT):
        self.n_steps, self.done, self.enabled = n_steps, 0, enabled
        self.stream = sys.stderr if stream is None else stream
        self.tty = hasattr(self.stream, "isatty") and self.stream.isatty()
        self.heartbeat = heartbeat
        self.start = time.perf_counter()
        self._lock = threading.Lock()

    def _write(self, line, final=False):
        with self._lock:
            if self.tty:
                self.stream.write("\r" + line.ljust(100) + ("\n" if final else ""))
            else:
                self.stream.write(line + "\n")
            self.stream.flush()

    def step(self, message):
        """One step done: the bar, the time so far and the estimated time left."""
        if not self.enabled:
            return
        self.done += 1
        elapsed = time.perf_counter() - self.start
        left = elapsed / self.done * (self.n_steps - self.done)
        width = 24
        filled = int(width * self.done / self.n_steps)
        bar = "#" * filled + "-" * (width - filled)
        eta = f", about {left:.0f} s left" if self.done < self.n_steps else ""
        self._write(
            f"[{bar}] {self.done}/{self.n_steps} {message} ({elapsed:.0f} s{eta})",
            final=self.done == self.n_steps,
        )

    @contextlib.contextmanager
    def working(self, message):
        """Within the block, say every ``heartbeat`` seconds that ``message`` still runs."""
        if not self.enabled:
            yield
            return
        stop = threading.Event()
        began = time.perf_counter()

        def beat():
            while not stop.wait(self.heartbeat):
                self._write(f"  {message}: still running ({time.perf_counter() - began:.0f} s)")

        thread = threading.Thread(target=beat, daemon=True)
        thread.start()
        try:
            yield
        finally:
            stop.set()
            thread.join()


@contextlib.contextmanager
def one_step(message, enabled=True):
    """A command of one long step: the heartbeat while it runs, then the step's line."""
    progress = Progress(1, enabled=enabled)
    with progress.working(message):
        yield
    progress.step(message)
