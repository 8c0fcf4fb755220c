"""``pcseg pick``: not built yet (issue 7)."""

from __future__ import annotations

import argparse

from ..errors import PcsegError


def add_args(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("args", nargs=argparse.REMAINDER, help=argparse.SUPPRESS)


def run(args: argparse.Namespace) -> int:
    raise PcsegError("'pcseg pick' is not available in this version yet")
