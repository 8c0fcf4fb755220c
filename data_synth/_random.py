"""Independent random streams drawn from one generator."""

from __future__ import annotations

import numpy as np

__all__ = ["substreams"]


def substreams(rng: np.random.Generator, n: int) -> list[np.random.Generator]:
    """``n`` independent generators seeded from ``rng`` (works on numpy < 1.25 too).

    Each part of a case draws from its own stream, so changing how much one part
    draws (more floor points, say) never shifts the others.
    """
    seeds = rng.integers(0, 2**63 - 1, size=n, dtype=np.int64)
    return [np.random.default_rng(np.random.SeedSequence(int(s))) for s in seeds]
