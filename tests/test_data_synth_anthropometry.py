"""data_synth.anthropometry: proportions and body-shape parameters."""

from __future__ import annotations

import numpy as np
import pytest

from data_synth.anthropometry import PROPORTIONS, BodyShape, sample_shape, shape_from
from pcseg.errors import InputError


def test_segment_lengths_add_up_to_the_joint_heights():
    p = PROPORTIONS
    assert p["thigh"] + p["shank"] + p["ankle_height"] == pytest.approx(p["hip_height"], abs=0.002)
    # arm hanging straight: fingertips near 0.377 H in the published table
    tip = p["shoulder_height"] - p["upper_arm"] - p["forearm"] - p["hand"]
    assert tip == pytest.approx(0.377, abs=0.03)
    assert p["hip_height"] < p["waist_height"] < p["chest_height"] < p["shoulder_height"]
    assert p["shoulder_height"] < p["neck_base_height"] < 1.0 - p["head_height"] + 0.01


def test_sampled_shapes_span_the_ranges():
    rng = np.random.default_rng(0)
    shapes = [sample_shape(rng) for _ in range(400)]
    stature = np.array([s.stature_m for s in shapes])
    girth = np.array([s.girth for s in shapes])
    assert stature.min() >= 1.45 and stature.max() <= 2.0
    assert stature.min() < 1.55 and stature.max() > 1.85
    assert girth.min() < 0.85 and girth.max() > 1.3
    assert {s.sex for s in shapes} == {"female", "male"}
    female = np.mean([s.stature_m for s in shapes if s.sex == "female"])
    male = np.mean([s.stature_m for s in shapes if s.sex == "male"])
    assert male - female > 0.08


def test_sexed_proportions():
    f, m = BodyShape(sex="female"), BodyShape(sex="male")
    assert f.shoulder_factor < m.shoulder_factor
    assert f.hip_factor > m.hip_factor


def test_shape_from_overrides_without_shifting_the_stream():
    a = shape_from({"stature_m": 1.9}, np.random.default_rng(5))
    b = shape_from(None, np.random.default_rng(5))
    assert a.stature_m == 1.9 and a.girth == b.girth and a.sex == b.sex
    c = shape_from(BodyShape(stature_m=1.5, sex="female", girth=1.4), np.random.default_rng(1))
    assert (c.stature_m, c.sex, c.girth) == (1.5, "female", 1.4)
    assert c.as_dict()["sex"] == "female"


@pytest.mark.parametrize(
    "params, match",
    [
        ({"stature_m": 1.2}, "stature_m"),
        ({"girth": 3}, "girth"),
        ({"sex": "x"}, "sex"),
        ({"height": 1.7}, "unknown"),
        ("tall", "BodyShape"),
    ],
)
def test_bad_shapes_are_refused(params, match):
    with pytest.raises(InputError, match=match):
        shape_from(params, np.random.default_rng(0))
