"""data_synth: synthetic human scans with true body parts and landmarks.

A posed, articulated body (anthropometric proportions, random shape) wrapped
in a smooth implicit surface, meshed, scanned by simulated depth cameras,
labelled per SPEC.md from its skeleton.

>>> case = generate_case("hands_joined", seed=3)          # doctest: +SKIP
>>> write_case(case, "case.ply")                          # doctest: +SKIP
"""

from __future__ import annotations

from .anthropometry import BodyShape
from .case import SynthCase, generate_case, write_case
from .dataset import generate_dataset
from .poses import POSES

__all__ = ["POSES", "BodyShape", "SynthCase", "generate_case", "write_case", "generate_dataset"]
