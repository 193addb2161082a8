"""The ``headmotion`` command's parser and entry point."""

import argparse
import contextlib
import difflib
import functools
import re
import signal
import sys
import threading

from .._files import WRITTEN
from ._examples import EXAMPLES


class _HelpFormatter(argparse.HelpFormatter):
    """Wraps paragraphs as argparse does, and keeps indented blocks (examples) as written."""

    def _fill_text(self, text, width, indent):
        blocks = []
        for block in text.split("\n\n"):
            if block.startswith("  "):
                blocks.append("\n".join(indent + line for line in block.splitlines()))
            else:
                blocks.append(super()._fill_text(block, width, indent))
        return "\n\n".join(blocks)


class _CommandParser(argparse.ArgumentParser):
    """argparse, with a suggestion for a near-miss sub-command or choice."""

    def error(self, message):
        wrong = re.search(r"invalid choice: '([^']*)' \(choose from (.*)\)", message)
        if wrong:
            choices = re.findall(r"'([^']*)'", wrong.group(2))
            close = difflib.get_close_matches(wrong.group(1), choices, n=1, cutoff=0.6)
            if close:
                message += f"; did you mean {close[0]!r}?"
        super().error(message)


def build_parser():
    """Build the argument parser of the ``headmotion`` command.

    Returns
    -------
    argparse.ArgumentParser
        The parser, with one sub-command per task.

    Examples
    --------
    >>> from sklearn_headmotion.cli import build_parser
    >>> build_parser().parse_args(["compare", "--quick"]).command
    'compare'
    """
    from . import (
        _convert_command,
        _corpus_commands,
        _predict_command,
        _rating_commands,
        _render_command,
        _score_command,
        _stream_command,
        _video_command,
    )

    parser = _CommandParser(
        prog="headmotion",
        formatter_class=_HelpFormatter,
        description=(
            "Speech-driven head motion synthesis: predict head rotation (pitch, yaw, "
            "roll) from speech with trajectory HMMs or a neural network."
        ),
    )
    parser.add_argument(
        "--version",
        action=_VersionAction,
        help="print the versions of the package, Python, the platform and the libraries "
        "(for a bug report) and exit",
    )
    commands = parser.add_subparsers(dest="command", metavar="COMMAND")
    _corpus_commands.add_commands(commands)
    _score_command.add_command(commands)
    _predict_command.add_command(commands)
    _convert_command.add_command(commands)
    _stream_command.add_command(commands)
    _video_command.add_command(commands)
    _render_command.add_command(commands)
    _rating_commands.add_commands(commands)
    for name, command in commands.choices.items():
        command.formatter_class = _HelpFormatter
        command.epilog = "examples:\n\n" + "\n".join(f"  {line}" for line in EXAMPLES[name])
    return parser


class _VersionAction(argparse.Action):
    """``--version``: :func:`sklearn_headmotion.show_versions`'s report, then exit."""

    def __init__(self, option_strings, dest, **kwargs):
        super().__init__(option_strings, dest, nargs=0, default=argparse.SUPPRESS, **kwargs)

    def __call__(self, parser, namespace, values, option_string=None):
        from ..utils._show_versions import versions_text

        print(versions_text())
        parser.exit()


#: Ctrl-C seen during the current command (see :func:`_on_interrupt`).
_INTERRUPTS = []
#: Ctrl-C that CPython swallowed, still to be raised (see :func:`_raise_lost_interrupt`).
_LOST = []


def _on_interrupt(signum, frame):
    """Python's own SIGINT handler, remembering that Ctrl-C came.

    Some libraries turn the KeyboardInterrupt raised inside their import into another
    error (NumPy's C extensions say "Importing the numpy C-extensions failed"); the
    command still knows that the user pressed Ctrl-C.
    """
    _INTERRUPTS.append(signum)
    raise KeyboardInterrupt


def _keep_swallowed_interrupts(unraisable, previous):
    """``sys.unraisablehook`` while a command runs: a KeyboardInterrupt that CPython
    cannot raise (inside a weakref callback, an ABC's subclass check, a destructor:
    "Exception ignored in ...") is kept, to be raised by the next import or when the
    command returns; anything else is reported as before."""
    if isinstance(unraisable.exc_value, KeyboardInterrupt):
        _LOST.append(signal.SIGINT)
        return
    previous(unraisable)


def _raise_lost_interrupt(event, args):
    """Audit hook: the next import after a swallowed Ctrl-C raises it again."""
    if _LOST and event == "import":
        _LOST.clear()
        raise KeyboardInterrupt


# An audit hook stays for the life of the process; this one does nothing unless a
# command's Ctrl-C was swallowed.
sys.addaudithook(_raise_lost_interrupt)


@contextlib.contextmanager
def _interrupts_remembered():
    """:func:`_on_interrupt` as SIGINT's handler while a command runs, where Python's
    default is in place (not where SIGINT is ignored, as in a shell's background job)."""
    _INTERRUPTS.clear()
    _LOST.clear()
    previous_hook = sys.unraisablehook
    sys.unraisablehook = functools.partial(_keep_swallowed_interrupts, previous=previous_hook)
    replace = (
        threading.current_thread() is threading.main_thread()
        and signal.getsignal(signal.SIGINT) is signal.default_int_handler
    )
    if replace:
        signal.signal(signal.SIGINT, _on_interrupt)
    try:
        yield
    finally:
        sys.unraisablehook = previous_hook
        if replace and signal.getsignal(signal.SIGINT) is _on_interrupt:
            signal.signal(signal.SIGINT, signal.default_int_handler)


def main(argv=None):
    """Run the ``headmotion`` command.

    Parameters
    ----------
    argv : list of str, default=None
        Arguments without the program name; ``sys.argv[1:]`` by default.

    Returns
    -------
    int
        Exit status: 0 on success, 1 on an error reported to the user, 130 after Ctrl-C.

    Examples
    --------
    >>> from sklearn_headmotion.cli import main
    >>> main(["compare", "--quick", "-o", "results/"])  # doctest: +SKIP
    0
    """
    written_before = len(WRITTEN)
    try:
        with _interrupts_remembered():
            status = _run(argv)
            if _LOST:  # swallowed, and no import came after it
                _LOST.clear()
                raise KeyboardInterrupt
            return status
    except BaseException as err:
        if not (_INTERRUPTS or isinstance(err, KeyboardInterrupt)):
            raise
        # Ctrl-C, at any moment from the start: what was half-written is gone (every
        # write is whole or nothing), the workers are ended; one line, and the shell's
        # status for an interrupt. A second Ctrl-C while the process winds down changes
        # nothing.
        signal.signal(signal.SIGINT, signal.SIG_IGN)
        # An interrupt inside code that ran through exec() of a string (libraries do so
        # as they import) marks it "unhandled" for CPython, which then ends the process
        # by SIGINT instead of our status; running one string through exec() clears it.
        exec("pass")
        print(f"headmotion: {_interrupted(written_before)}", file=sys.stderr)
        return 130


def _run(argv):
    """Parse ``argv`` and run its command; errors for the user as one line."""
    from ._common import CommandError
    from ._messages import for_command_line, warnings_as_lines

    parser = build_parser()
    args = parser.parse_args(argv)
    if args.command is None:
        parser.print_help()
        return 0
    try:
        with warnings_as_lines():
            return args.func(args)
    except (CommandError, ValueError, OSError, ImportError) as err:
        if _INTERRUPTS:  # what Ctrl-C became inside a library: the interrupt
            raise KeyboardInterrupt from err
        # Every error the package raises for bad input names the problem: one line.
        print(f"headmotion: error: {for_command_line(str(err))}", file=sys.stderr)
        return 1
    except Exception as err:
        # Imported here: joblib is not needed to print --help.
        from ..utils._parallel import worker_death_errors

        if not isinstance(err, worker_death_errors()):
            raise
        # A worker died outside the comparison's systems (features, scores): joblib's
        # message, which says what may have killed it.
        print(f"headmotion: error: a worker process died: {err}", file=sys.stderr)
        return 1


def _interrupted(written_before):
    """The line for a command interrupted by Ctrl-C: nothing written, or what was kept."""
    kept = WRITTEN[written_before:]
    if not kept:
        return "interrupted; nothing written"
    shown = ", ".join(kept[:3]) + (f" and {len(kept) - 3} more" if len(kept) > 3 else "")
    return f"interrupted; kept {len(kept)} file(s) written whole before it: {shown}"
