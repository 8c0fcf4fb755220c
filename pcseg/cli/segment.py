"""``pcseg segment``: not built yet (issue 6)."""

from __future__ import annotations

import argparse

from ..errors import PcsegError


def add_args(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("args", nargs=argparse.REMAINDER, help=argparse.SUPPRESS)


def run(args: argparse.Namespace) -> int:
    raise PcsegError("'pcseg segment' is not available in this version yet")
