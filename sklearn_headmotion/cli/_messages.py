"""What the command line prints: the library's messages with flags for keywords.

The package's errors and warnings name the Python keyword to use (``overwrite=True``,
``layout='flat'``); a command-line user needs the flag to type. :func:`for_command_line`
rewrites one into the other, the one place where the two spellings meet, so that no
message exists in two copies.
"""

import contextlib
import re
import warnings

__all__ = ["for_command_line", "warnings_as_lines"]

#: Keyword -> flag, for the keywords that messages advise and the commands take.
FLAGS = {
    "overwrite": "--overwrite",
    "recursive": "--recursive",
    "trust_pickle": "--trust-pickle",
    "split_at_pauses": "--split-at-pauses",
    "on_unpaired='warn'": "--skip-unpaired",
    "layout": "--layout",
    "preset": "--preset",
    "up_axis": "--up-axis",
    "center": "--center",
    "frame_rate": "--frame-rate",
    "pose_rate": "--pose-rate",
    "max_gap": "--max-gap",
    "evaluation='cross-validation'": "compare without --split",
    "evaluation='split'": "--split",
    "folds": "--folds",
    "n_jobs": "--n-jobs",
}

_TRUE = re.compile(r"\b([a-z_]+)=True\b")
_VALUE = re.compile(r"\b([a-z_]+)=(?:'([^']*)'|(-?[0-9][0-9.]*|[A-Z]\b))")


def _flag_with_value(match):
    whole = match.group(0)
    if whole in FLAGS:  # a keyword and value with a flag of their own
        return FLAGS[whole]
    name, value = match.group(1), match.group(2) or match.group(3)
    flag = FLAGS.get(name)
    return f"{flag} {value}" if flag else whole


def for_command_line(message):
    """``message`` with the keywords the commands take written as their flags.

    Parameters
    ----------
    message : str
        An error or warning of the package.

    Returns
    -------
    str

    Examples
    --------
    >>> for_command_line("b.csv exists; it is not replaced without overwrite=True")
    'b.csv exists; it is not replaced without --overwrite'
    >>> for_command_line("Pass layout='flat' (and recursive=True for files at any depth).")
    'Pass --layout flat (and --recursive for files at any depth).'
    """
    message = _TRUE.sub(lambda m: FLAGS.get(m.group(1), m.group(0)), message)
    return _VALUE.sub(_flag_with_value, message)


@contextlib.contextmanager
def warnings_as_lines():
    """While a command runs, each warning it shows is one line, with flags for keywords.

    Only the format changes (``warnings.formatwarning``): where warnings go, and a
    caller that records them (``warnings.catch_warnings(record=True)``), stay as they are.
    """

    def line(message, category, filename, lineno, line=None):
        return f"headmotion: warning: {for_command_line(str(message)).replace(chr(10), ' ')}\n"

    formatted = warnings.formatwarning
    warnings.formatwarning = line
    try:
        yield
    finally:
        warnings.formatwarning = formatted
