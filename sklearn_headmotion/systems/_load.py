"""Where a model comes from: a model file, or a built-in model by name.

The one dispatch between the two (:func:`load_model`), which the command line, the
stream and the rating kit use; ``_trained`` reads files and ``_pretrained`` the built-in
models, and neither imports this module.
"""

import difflib
import os

from .._compat import validate_params
from .._files import raise_if_unreadable
from ._names import SYSTEMS
from ._pretrained import PRETRAINED, load_pretrained
from ._trained import TrainedSystem

__all__ = ["load_model"]


@validate_params(
    {"path": [str, os.PathLike], "trust_pickle": ["boolean"]},
    prefer_skip_nested_validation=True,
)
def load_model(path, *, trust_pickle=False):
    """Read a model file (:meth:`TrainedSystem.load`), or a built-in model by name.

    Parameters
    ----------
    path : str or path-like
        A ``.skops`` file, or (with ``trust_pickle``) a joblib pickle; or the name of a
        built-in model (``"natural"``, ``"energy-timed"``:
        :func:`~sklearn_headmotion.load_pretrained`). A file that exists wins over a
        name.
    trust_pickle : bool, default=False
        Read a pickle, which runs code as it loads: only for files you made.

    Returns
    -------
    system : TrainedSystem
        The system, from the file or built in.

    Raises
    ------
    FileNotFoundError
        ``path`` is neither a file nor a built-in model; the message lists those.

    Examples
    --------
    >>> from sklearn_headmotion import load_model
    >>> load_model("natural")  # a built-in model by name; a path reads a model file
    TrainedSystem(name='natural', sr=16000, frame_rate=100)
    """
    raise_if_unreadable(path, "model file")
    if not os.path.exists(path):
        if os.fspath(path) in PRETRAINED:
            return load_pretrained(os.fspath(path))
        raise FileNotFoundError(_not_a_model(os.fspath(path)))
    return TrainedSystem.load(path, trust_pickle=trust_pickle)


def _not_a_model(name):
    """Why ``name`` is neither a model file nor a built-in model, and what to do."""
    ready = ", ".join(PRETRAINED)
    if name in SYSTEMS:
        return (
            f"{name!r} is a system to train before it predicts (the built-in models, "
            f"ready to predict, are {ready}): train it on a corpus with headmotion train "
            f"--corpus DIR --model {name} -o {name}.skops (train_system({name!r}, corpus) "
            f"in Python) and give that model file"
        )
    close = difflib.get_close_matches(name, [*PRETRAINED, *SYSTEMS], n=1, cutoff=0.75)
    hint = f"; did you mean {close[0]!r}?" if close else ""
    return f"model file not found: {name} (nor is it a built-in model: {ready}){hint}"
