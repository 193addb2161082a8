"""The ``headmotion`` command's parser and entry point."""

import argparse
import signal
import sys

from .._files import WRITTEN
from .._version import __version__


def build_parser():
    """Build the argument parser of the ``headmotion`` command.

    Returns
    -------
    argparse.ArgumentParser
        The parser, with one sub-command per task.
    """
    from . import (
        _corpus_commands,
        _predict_command,
        _rating_commands,
        _stream_command,
        _video_command,
    )

    parser = argparse.ArgumentParser(
        prog="headmotion",
        description=(
            "Speech-driven head motion synthesis: predict head rotation (pitch, yaw, "
            "roll) from speech with trajectory HMMs or a neural network."
        ),
    )
    parser.add_argument("--version", action="version", version=f"%(prog)s {__version__}")
    commands = parser.add_subparsers(dest="command", metavar="COMMAND")
    _corpus_commands.add_commands(commands)
    _predict_command.add_command(commands)
    _stream_command.add_command(commands)
    _video_command.add_command(commands)
    _rating_commands.add_commands(commands)
    return parser


def main(argv=None):
    """Run the ``headmotion`` command.

    Parameters
    ----------
    argv : list of str, default=None
        Arguments without the program name; ``sys.argv[1:]`` by default.

    Returns
    -------
    int
        Exit status: 0 on success, 1 on an error reported to the user.
    """
    written_before = len(WRITTEN)
    try:
        return _run(argv)
    except KeyboardInterrupt:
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
