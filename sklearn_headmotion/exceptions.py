"""The package's errors, as :mod:`sklearn.exceptions` holds scikit-learn's.

Every error about a file carries the file's path (and the utterance or line where it is
known) as attributes, so that a program can tell which input failed without parsing
the message; each is also the built-in exception that fits (a bad file's content is a
``ValueError``), so ``except ValueError`` keeps working. The command line prints them as
one line, naming the file.

Examples
--------
>>> from sklearn_headmotion.exceptions import PoseFileError
>>> err = PoseFileError("'take.csv', data row 3: column 'yaw_deg' is 'x'", path="take.csv", line=4)
>>> isinstance(err, ValueError), err.path, err.line
(True, 'take.csv', 4)
"""

import os

from ._docstrings import Substitution

__all__ = [
    "CorpusError",
    "HeadMotionError",
    "ModelFileError",
    "PoseFileError",
    "VideoError",
]


#: Every error's parameters, shared by their docstrings.
_PARAMETERS = """Parameters
    ----------
    message : str
        What is wrong, naming the input (the whole message the command line prints).
    path : str or path-like, default=None
        The file or folder at fault.
    utterance : str or int, default=None
        The utterance at fault (its id, or its index in a collection).
    line : int, default=None
        The line of ``path`` at fault, counting from 1."""


@Substitution(parameters=_PARAMETERS)
class HeadMotionError(Exception):
    """Base class of the package's errors.

    {parameters}

    Attributes
    ----------
    path : str or None
        ``path`` as a string.
    utterance : str, int or None
        The utterance at fault.
    line : int or None
        The line at fault.

    Examples
    --------
    >>> from sklearn_headmotion.exceptions import HeadMotionError
    >>> str(HeadMotionError("'a.wav' is empty.", path="a.wav"))
    "'a.wav' is empty."
    """

    def __init__(self, message, *, path=None, utterance=None, line=None):
        super().__init__(message)
        self.path = None if path is None else os.fspath(path)
        self.utterance = utterance
        self.line = line


@Substitution(parameters=_PARAMETERS)
class CorpusError(HeadMotionError, ValueError):
    """A corpus that cannot be read as one: unpaired files, mixed rates, bad layout.

    {parameters}

    Examples
    --------
    >>> from sklearn_headmotion.exceptions import CorpusError
    >>> issubclass(CorpusError, ValueError)
    True
    """


@Substitution(parameters=_PARAMETERS)
class PoseFileError(HeadMotionError, ValueError):
    """A pose file (CSV, OpenFace, BVH, a motion-capture text) whose content is wrong.

    {parameters}

    Examples
    --------
    >>> from sklearn_headmotion.exceptions import PoseFileError
    >>> PoseFileError("'x.bvh' has no joint 'Head'.", path="x.bvh").path
    'x.bvh'
    """


@Substitution(parameters=_PARAMETERS)
class ModelFileError(HeadMotionError, ValueError):
    """A model file that is not one, is damaged, or names a type that is not trusted.

    {parameters}

    Examples
    --------
    >>> from sklearn_headmotion.exceptions import ModelFileError
    >>> issubclass(ModelFileError, ValueError)
    True
    """


@Substitution(parameters=_PARAMETERS)
class VideoError(HeadMotionError, ValueError):
    """A video that cannot be read, or whose faces cannot be tracked.

    {parameters}

    Examples
    --------
    >>> from sklearn_headmotion.exceptions import VideoError
    >>> VideoError("'clip.mp4' has no video stream.", path="clip.mp4").path
    'clip.mp4'
    """
