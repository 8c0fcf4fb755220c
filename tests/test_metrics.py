"""Metrics on hand-made label arrays with known answers."""

import numpy as np
import pytest

from pcseg.errors import InputError
from pcseg.metrics import (
    apply_mapping,
    boundary_distance,
    landmark_errors,
    majority_mapping,
    per_part_iou,
    score_labels,
    swap_left_right,
)


@pytest.fixture
def line_body():
    """1100 points on a line, 100 per body part 1..11, 1 unit apart; height 1100."""
    truth = np.repeat(np.arange(1, 12), 100)
    points = np.column_stack([np.zeros(1100), np.zeros(1100), np.arange(1100.0)])
    return points, truth


def test_perfect_labelling_scores_one(line_body):
    points, truth = line_body
    s = score_labels(truth, truth, points, height=1100.0)
    assert s.accuracy == 1.0
    assert s.miou == 1.0
    assert s.tolerant_accuracy == 1.0
    assert s.left_right_correct
    assert all(v == 1.0 for v in s.part_iou.values())


def test_all_wrong_scores_zero(line_body):
    points, truth = line_body
    pred = np.where(truth == 11, 1, truth + 1)
    s = score_labels(pred, truth, points, height=1100.0)
    assert s.accuracy == 0.0
    assert s.miou == 0.0
    assert s.tolerant_accuracy == 0.0


def test_left_right_swap_is_detected(line_body):
    points, truth = line_body
    swapped = swap_left_right(truth)
    s = score_labels(swapped, truth, points, height=1100.0)
    assert not s.left_right_correct
    # the eight limb parts are wrong, torso (9, 10) and head (11) right
    assert s.accuracy == pytest.approx(300 / 1100)
    assert s.part_iou["left_lower_arm"] == 0.0
    assert s.part_iou["head"] == 1.0


def test_swap_is_an_involution():
    labels = np.arange(12)
    assert np.array_equal(swap_left_right(swap_left_right(labels)), labels)
    assert swap_left_right(np.array([1, 2, 5, 6])).tolist() == [3, 4, 7, 8]


def test_missing_part_gets_zero_iou_and_halves_the_neighbour(line_body):
    points, truth = line_body
    pred = truth.copy()
    pred[truth == 2] = 1  # left upper arm swallowed by the lower arm
    iou = per_part_iou(pred, truth)
    assert iou[2] == 0.0
    assert iou[1] == pytest.approx(100 / 200)
    s = score_labels(pred, truth, points, height=1100.0)
    assert s.miou == pytest.approx((9 + 0.5) / 11)


def test_part_in_neither_is_nan_and_left_out_of_miou(line_body):
    points, truth = line_body
    keep = truth != 11
    s = score_labels(truth[keep], truth[keep], points[keep], height=1100.0)
    assert np.isnan(s.part_iou["head"])
    assert s.miou == 1.0


def test_majority_mapping_of_clusters(line_body):
    points, truth = line_body
    clusters = np.repeat([5, 9], 550)  # cluster 5 covers parts 1-5 and half of 6
    mapping = majority_mapping(clusters, truth)
    assert mapping[5] in {1, 2, 3, 4, 5}
    assert mapping[9] in {7, 8, 9, 10, 11}
    mapped = apply_mapping(clusters, mapping)
    assert set(np.unique(mapped)) == {mapping[5], mapping[9]}


def test_cluster_relabelling_of_perfect_partition_is_perfect(line_body):
    points, truth = line_body
    clusters = (truth * 7) % 13 + 20  # a bijective renaming of the parts
    s = score_labels(clusters, truth, points, height=1100.0, clusters=True)
    assert s.accuracy == 1.0
    assert s.miou == 1.0
    assert s.mapping[int(clusters[0])] == 1


def test_apply_mapping_unknown_ids_become_background():
    out = apply_mapping(np.array([1, 2, 99]), {1: 4, 2: 5})
    assert out.tolist() == [4, 5, 0]
    assert apply_mapping(np.array([3]), {}).tolist() == [0]


def test_tolerance_ignores_boundary_points(line_body):
    points, truth = line_body
    pred = truth.copy()
    # shift every boundary by 5 points (within 2% of 1100 = 22 units)
    for b in range(100, 1100, 100):
        pred[b : b + 5] = truth[b - 1]
    s = score_labels(pred, truth, points, height=1100.0)
    assert s.accuracy < 1.0
    assert s.tolerant_accuracy == 1.0


def test_boundary_distance_on_a_line():
    points = np.column_stack([np.arange(10.0), np.zeros(10), np.zeros(10)])
    truth = np.array([1] * 5 + [2] * 5)
    d = boundary_distance(points, truth)
    assert d.tolist() == [5, 4, 3, 2, 1, 1, 2, 3, 4, 5]
    assert np.all(np.isinf(boundary_distance(points, np.ones(10, int))))


def test_landmark_error_is_relative_to_height():
    pred = {"fp1": np.array([0.0, 0.0, 0.0]), "fp2": np.array([3.0, 4.0, 0.0])}
    true = {"fp1": np.array([0.0, 0.0, 1.0]), "fp2": np.array([0.0, 0.0, 0.0]), "fp3": np.zeros(3)}
    err = landmark_errors(pred, true, height=10.0)
    assert err == {"fp1": pytest.approx(0.1), "fp2": pytest.approx(0.5)}
    with pytest.raises(InputError):
        landmark_errors(pred, true, height=0.0)


def test_count_mismatch_is_an_error(line_body):
    points, truth = line_body
    with pytest.raises(InputError, match="not labellings of the same scan"):
        score_labels(truth[:-1], truth, points, height=1.0)
    with pytest.raises(InputError, match="points should have shape"):
        score_labels(truth, truth, points[:-1], height=1.0)


def test_background_counts_in_accuracy_but_not_in_miou():
    points = np.column_stack([np.arange(4.0), np.zeros(4), np.zeros(4)])
    truth = np.array([0, 0, 1, 1])
    pred = np.array([1, 1, 1, 1])
    s = score_labels(pred, truth, points, height=4.0)
    assert s.accuracy == 0.5
    assert s.miou == 0.5
