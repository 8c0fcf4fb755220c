"""The ``--units`` / ``--up`` options that every command reading a raw scan shares.

Their values are checked once, where they are used: :func:`pcseg.prepare.prepare_scan`.
"""

from __future__ import annotations

import argparse


def add_frame_args(parser: argparse.ArgumentParser) -> None:
    """Add ``--units`` and ``--up`` to ``parser``."""
    parser.add_argument(
        "--units", help="input units: m, cm, mm or metres per unit (default: guess)"
    )
    parser.add_argument("--up", help="input up axis: x, y, z, -x, -y, -z (default: guess)")


def units_value(text: str | None) -> str | float | None:
    """``--units`` as prepare_scan takes it: a unit name, or a number of metres per unit."""
    if text is None:
        return None
    try:
        return float(text)
    except ValueError:
        return text
