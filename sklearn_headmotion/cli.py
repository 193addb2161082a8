"""The ``headmotion`` command."""

import argparse
import sys

from ._version import __version__


def build_parser():
    """Build the argument parser of the ``headmotion`` command.

    Returns
    -------
    argparse.ArgumentParser
        The parser, with one sub-command per task.
    """
    parser = argparse.ArgumentParser(
        prog="headmotion",
        description=(
            "Speech-driven head motion synthesis: predict head rotation (pitch, yaw, "
            "roll) from speech with trajectory HMMs or a neural network."
        ),
    )
    parser.add_argument("--version", action="version", version=f"%(prog)s {__version__}")
    parser.add_subparsers(dest="command", metavar="COMMAND")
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
        Exit status.
    """
    parser = build_parser()
    args = parser.parse_args(argv)
    if args.command is None:
        parser.print_help()
        return 0
    return args.func(args)


if __name__ == "__main__":
    sys.exit(main())
