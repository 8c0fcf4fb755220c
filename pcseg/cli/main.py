"""Entry point of the ``pcseg`` console script.

Every subcommand module has ``add_args(parser)`` and ``run(args) -> int``.
A :class:`~pcseg.errors.PcsegError` becomes one line on stderr and exit code
2; ``--debug`` shows its traceback instead.
"""

from __future__ import annotations

import argparse
import importlib
import logging
import sys

from .. import __version__
from ..errors import PcsegError

#: subcommand -> (module under pcseg.cli, one-line help)
SUBCOMMANDS: dict[str, tuple[str, str]] = {
    "info": ("info", "describe a scan: points, faces, bounding box, guessed units and up axis"),
    "synth": ("synth", "generate synthetic human scans with true parts and landmarks"),
    "features": ("features", "detect HKS feature points (candidate landmarks)"),
    "segment": ("segment", "segment a scan into the 11 body parts"),
    "baseline": ("baseline", "segment with a baseline method (k-means) for comparison"),
    "eval": ("eval", "score results against ground truth"),
    "view": ("view", "show a cloud coloured by part in an Open3D window"),
    "pick": ("pick", "click landmarks in an Open3D window and save them as JSON"),
}


def build_parser(commands: list[str] | None = None) -> argparse.ArgumentParser:
    """The ``pcseg`` parser; only the subcommands in ``commands`` (default: all) get their options.

    Subcommand modules are imported only when their options are needed, so
    ``pcseg --version`` or ``pcseg info`` do not pay for scikit-learn or SciPy.
    """
    parser = argparse.ArgumentParser(
        prog="pcseg",
        description="Semantic segmentation of human body scans (heat kernel + geodesic distance).",
    )
    parser.add_argument("--version", action="version", version=f"pcseg {__version__}")
    _add_common(parser, lambda value: value)
    # the same options after the subcommand; SUPPRESS keeps them from resetting ones given before it
    common = argparse.ArgumentParser(add_help=False)
    _add_common(common, lambda _: argparse.SUPPRESS)
    sub = parser.add_subparsers(dest="command", metavar="COMMAND")
    for name, (module_name, help_text) in SUBCOMMANDS.items():
        sp = sub.add_parser(name, help=help_text, description=help_text, parents=[common])
        if commands is None or name in commands:
            module = importlib.import_module(f"{__package__}.{module_name}")
            module.add_args(sp)
            sp.set_defaults(_run=module.run)
    return parser


def _add_common(parser: argparse.ArgumentParser, default) -> None:
    """``-v``, ``-q``, ``--debug``: accepted both before and after the subcommand."""
    parser.add_argument(
        "-v", "--verbose", action="count", default=default(0), help="more log output"
    )
    parser.add_argument("-q", "--quiet", action="count", default=default(0), help="less log output")
    parser.add_argument(
        "--debug", action="store_true", default=default(False), help="show tracebacks of errors"
    )


#: the loggers that ``-v`` and ``-q`` move; the libraries underneath (Open3D,
#: matplotlib's font search) stay at warnings
OWN_LOGGERS = ("pcseg", "data_synth", "viewer")


def _configure_logging(verbose: int, quiet: int) -> None:
    level = max(logging.DEBUG, min(logging.INFO - 10 * verbose + 10 * quiet, logging.CRITICAL))
    logging.basicConfig(
        level=max(level, logging.WARNING),
        format="pcseg: %(levelname)s: %(message)s",
        stream=sys.stderr,
        force=True,
    )
    for name in OWN_LOGGERS:
        logging.getLogger(name).setLevel(level)


def main(argv: list[str] | None = None) -> int:
    """Run ``pcseg`` with ``argv`` (default: ``sys.argv[1:]``); return the exit code."""
    argv = sys.argv[1:] if argv is None else list(argv)
    # the common options take no value, so the first word that is not an option is the command
    command = next((a for a in argv if not a.startswith("-")), None)
    parser = build_parser([command] if command in SUBCOMMANDS else [])
    args = parser.parse_args(argv)
    if not getattr(args, "command", None):
        parser.print_help(sys.stderr)
        return 2
    _configure_logging(args.verbose, args.quiet)
    try:
        return int(args._run(args) or 0)
    except PcsegError as exc:
        if args.debug:
            raise
        sys.stderr.write(f"pcseg {args.command}: error: {exc}\n")
        return 2
    except KeyboardInterrupt:
        sys.stderr.write(f"pcseg {args.command}: interrupted\n")
        return 130


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
