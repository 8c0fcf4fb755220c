"""A dataset of synthetic cases spanning postures x body shapes x scan settings."""

from __future__ import annotations

import logging
from pathlib import Path
from typing import Callable

import numpy as np

from pcseg import io
from pcseg.errors import InputError, WriteError

from .case import generate_case, write_case
from .poses import POSES

__all__ = ["generate_dataset", "plan_dataset"]

log = logging.getLogger(__name__)


def plan_dataset(n: int, seed: int = 0) -> list[dict]:
    """The settings of each case of an ``n``-case dataset.

    Postures cycle (every posture appears once ``n >= 11``); body build
    (slim / average / heavy), sex, units, up axis, floor, outliers and the
    number of cameras are spread so every combination of a few appears.

    Returns
    -------
    plan : list of dict
        ``name``, ``pose``, ``seed`` and :func:`generate_case` keyword arguments.
    """
    if n < 1:
        raise InputError(f"a dataset needs at least one case, n is {n}")
    rng = np.random.default_rng(seed)
    seeds = rng.integers(0, 2**31 - 1, n)
    girths = (0.82, 1.0, 1.3)
    plan = []
    for i in range(n):
        k, p = divmod(i, len(POSES))  # round k, posture p: settings vary across rounds
        plan.append(
            {
                "name": f"case_{i:03d}",
                "pose": POSES[p],
                "seed": int(seeds[i]),
                "units": ("m", "mm")[(p + k) % 2],
                "up": ("z", "y")[(p // 2 + k // 2 + k) % 2],
                "floor": bool((p + 2 * k) % 3 == 1),
                "outliers": bool((2 * p + k) % 4 == 3),
                "n_cameras": int(4 + (3 * p + k) % 5),
                "shape": {
                    "sex": ("female", "male")[(p + p // 3 + k) % 2],
                    "girth": round(float(girths[(p + 2 * k) % 3] * rng.uniform(0.93, 1.07)), 3),
                },
            }
        )
    return plan


def generate_dataset(
    out_dir: str | Path,
    n: int = 60,
    seed: int = 0,
    progress: Callable[[int, int, str], None] | None = None,
    mesh: bool = False,
    on_case: Callable[[object, dict], None] | None = None,
) -> Path:
    """Generate ``n`` cases into ``out_dir`` and write its ``index.json``.

    Parameters
    ----------
    out_dir : path-like
        Folder to fill (created if missing).
    n : int
        Number of cases.
    seed : int
        Dataset seed; each case gets its own seed from it.
    progress : callable, optional
        Called as ``progress(i, n, name)`` after each case is written.
    mesh : bool
        Also write each case's labelled body mesh.
    on_case : callable, optional
        Called as ``on_case(case, entry)`` with each generated case.

    Returns
    -------
    index : Path
        ``out_dir / "index.json"``.
    """
    out = Path(out_dir)
    if out.exists() and not out.is_dir():
        raise WriteError(f"{out}: exists and is not a folder")
    out.mkdir(parents=True, exist_ok=True)
    cases = []
    for i, item in enumerate(plan_dataset(n, seed)):
        kwargs = {k: v for k, v in item.items() if k not in ("name", "pose", "seed")}
        case = generate_case(item["pose"], item["seed"], **kwargs)
        entry = write_case(case, out / f"{item['name']}.ply", mesh=mesh)
        cases.append(entry)
        if on_case is not None:
            on_case(case, entry)
        log.debug("wrote %s (%s, %d points)", item["name"], item["pose"], len(case.points))
        if progress is not None:
            progress(i + 1, n, item["name"])
    index = {"generator": "data_synth", "version": 1, "seed": int(seed), "cases": cases}
    return io.write_json(out / "index.json", index)
