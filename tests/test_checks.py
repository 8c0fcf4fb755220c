"""pcseg.checks: point arrays validated once, with messages that say what is wrong."""

from __future__ import annotations

import logging

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from hypothesis.extra import numpy as hnp

from pcseg.checks import MAX_NONFINITE_FRACTION, finite_point_mask
from pcseg.errors import InputError, PcsegError


def test_clean_cloud_is_all_usable(body_points):
    mask = finite_point_mask(body_points, min_points=10)
    assert mask.shape == (len(body_points),) and mask.dtype == bool and mask.all()


@pytest.mark.parametrize("shape", [(10, 2), (10,), (10, 3, 1), (3, 10)])
def test_wrong_shape_is_named(shape):
    with pytest.raises(InputError, match=r"shape \(n, 3\)") as info:
        finite_point_mask(np.ones(shape), what="cloud.ply")
    assert str(shape) in str(info.value) and "cloud.ply" in str(info.value)


def test_empty_cloud():
    with pytest.raises(InputError, match="empty"):
        finite_point_mask(np.empty((0, 3)))


@pytest.mark.parametrize("bad_value", [np.nan, np.inf, -np.inf])
def test_a_few_nonfinite_points_are_dropped_with_a_warning(bad_value, body_points, caplog):
    points = body_points.copy()
    bad = [3, 77, 500]
    points[bad, [0, 1, 2]] = bad_value  # one bad coordinate per point is enough
    with caplog.at_level(logging.WARNING, logger="pcseg"):
        mask = finite_point_mask(points, what="scan.ply")
    assert np.flatnonzero(~mask).tolist() == bad
    assert any(
        "dropping 3 of 600" in r.getMessage() and "scan.ply" in r.getMessage()
        for r in caplog.records
    )


def test_threshold_of_nonfinite_points(rng):
    points = rng.normal(size=(100, 3))
    allowed = int(MAX_NONFINITE_FRACTION * 100)
    points[:allowed] = np.nan
    assert finite_point_mask(points).sum() == 100 - allowed
    points[allowed] = np.nan
    with pytest.raises(InputError, match=f"{allowed + 1} of 100 points have NaN"):
        finite_point_mask(points)


def test_all_nonfinite_is_refused():
    with pytest.raises(InputError, match="NaN or infinite"):
        finite_point_mask(np.full((20, 3), np.nan))


def test_fewer_points_than_needed(rng):
    with pytest.raises(InputError, match="has 8 usable points; at least 50 are needed"):
        finite_point_mask(rng.normal(size=(8, 3)), min_points=50)
    points = rng.normal(size=(50, 3))
    points[0, 0] = np.nan  # 49 usable of 50
    with pytest.raises(InputError, match="has 49 usable points"):
        finite_point_mask(points, min_points=50)


def test_all_points_identical():
    points = np.tile([1.0, 2.0, 3.0], (30, 1))
    with pytest.raises(InputError, match="identical"):
        finite_point_mask(points)
    points[0] = np.nan  # still no shape once the bad point is gone
    with pytest.raises(InputError, match="all 29 points are identical"):
        finite_point_mask(points)


def test_a_single_point_has_no_shape():
    with pytest.raises(InputError, match="single usable point"):
        finite_point_mask(np.array([[0.0, 1.0, 2.0]]))


def test_collinear_points_are_not_identical():
    points = np.zeros((5, 3))
    points[:, 2] = np.arange(5)
    assert finite_point_mask(points).all()


def test_errors_belong_to_the_family():
    assert issubclass(InputError, PcsegError) and issubclass(InputError, ValueError)


@settings(max_examples=40, deadline=None)
@given(
    hnp.arrays(
        np.float64,
        st.tuples(st.integers(2, 60), st.just(3)),
        elements=st.one_of(st.floats(-1e3, 1e3), st.sampled_from([np.nan, np.inf, -np.inf])),
    )
)
def test_mask_is_exactly_the_finite_rows_or_a_clear_refusal(points):
    finite_rows = np.isfinite(points).all(axis=1)
    try:
        mask = finite_point_mask(points)
    except InputError as exc:  # refused: say why, and it must be a reason that holds
        msg = str(exc)
        too_many = (~finite_rows).sum() > MAX_NONFINITE_FRACTION * len(points)
        good = points[finite_rows]
        no_shape = len(good) < 2 or np.all(np.ptp(good, axis=0) == 0)
        assert (too_many and "NaN or infinite" in msg) or (no_shape and "no shape" in msg)
    else:
        np.testing.assert_array_equal(mask, finite_rows)
