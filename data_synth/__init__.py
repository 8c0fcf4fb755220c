"""data_synth: synthetic human scans with true body parts and landmarks.

A posed, articulated body (segment lengths as fractions of stature from the
Drillis & Contini table; random stature, build, sex, shoulder and hip width)
is wrapped in a smooth implicit surface, meshed by marching cubes, labelled
per SPEC.md from its skeleton and scanned by simulated depth cameras.

Modules: ``anthropometry`` (proportions, :class:`BodyShape`), ``poses`` (the
eleven postures), ``skeleton`` (kinematics), ``sdf`` and ``body`` (the
implicit surface), ``surface`` (mesh), ``labels`` and ``landmarks`` (ground
truth), ``scanner`` (cameras, noise, floor, outliers), ``frames`` (units, up
axis, facing), ``case`` and ``dataset`` (generation and files), ``preview``.

Conventions. Internally: metres, ``+z`` up, the person facing ``+y``, their
own left at ``-x``. Output: metres or millimetres, Z-up or Y-up, the person
facing ``meta["facing_deg"]``; ``meta["up_vector"]``, ``meta["forward_vector"]``
and ``meta["left_vector"]`` (= up x forward) give the person's frame in output
axes, and the floor is at height 0 along the up axis. Labels: 1..11 on the
body, 0 for floor and outliers.

Files of a case ``NAME``: ``NAME.ply`` (the cloud, geometry only),
``NAME.truth.ply`` (same points, ``label``), ``NAME.landmarks.json``
(``fp1``..``fp13`` plus ``"meta"``), optionally ``NAME.mesh.ply`` (the
labelled body mesh); a dataset adds ``index.json``.

>>> case = generate_case("hands_joined", seed=3)          # doctest: +SKIP
>>> write_case(case, "case.ply")                          # doctest: +SKIP
"""

from __future__ import annotations

from .anthropometry import BodyShape
from .case import SynthCase, generate_case, write_case
from .dataset import generate_dataset
from .poses import POSES

__all__ = ["POSES", "BodyShape", "SynthCase", "generate_case", "write_case", "generate_dataset"]
