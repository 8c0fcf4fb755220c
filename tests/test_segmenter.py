"""The method end to end on synthetic scans: labels, landmarks, override, invariance."""

import numpy as np
import pytest

import data_synth
from pcseg.geodesic import geodesic_distances, geodesic_graph, largest_components
from pcseg.landmarks import MIN_ROOT_DISTANCE, limb_profile
from pcseg.metrics import per_part_iou, score_labels
from pcseg.parts import LANDMARK_KEYS
from pcseg.prepare import prepare_scan
from pcseg.segmenter import (
    KNEE_HEAD_SHARE,
    LEG_HEAD_SHARE,
    Segmenter,
    _beside_torso,
    _leg_root_floor,
    _live_candidates,
    _locate_and_peel,
    _release_torso_surface,
    _straight_knee_distance,
)
from tests.shapes import SEGMENTS, capsule_surface


@pytest.fixture(scope="module")
def a_pose():
    return data_synth.generate_case("a_pose", seed=5)


@pytest.fixture(scope="module")
def a_pose_fit(a_pose):
    return Segmenter().fit(a_pose.points)


def _fit_generated(pose, seed, **kwargs):
    """A data_synth case and the Segmenter fitted to it."""
    case = data_synth.generate_case(pose, seed=seed, **kwargs)
    return case, Segmenter().fit(case.points)


def _share_labelled(case, fit, truth_parts, parts):
    """Share of the points of ``truth_parts`` that came out as one of ``parts``."""
    truth = np.isin(case.labels, truth_parts)
    return float(np.mean(np.isin(fit.labels_[truth], parts)))


def test_every_point_gets_exactly_one_body_label(a_pose, a_pose_fit):
    labels = a_pose_fit.labels_
    assert labels.shape == (len(a_pose.points),)
    assert labels.dtype == np.int64
    assert labels.min() >= 0 and labels.max() <= 11
    body = a_pose.labels > 0
    assert np.all(labels[body] > 0)
    assert set(np.unique(labels)) >= set(range(1, 12)), "all eleven parts appear"


def test_a_pose_beats_the_kmeans_baseline(a_pose, a_pose_fit):
    from pcseg.baseline import KMeansSegmenter

    h = a_pose.meta["stature_m"]
    s = score_labels(
        a_pose_fit.labels_,
        a_pose.labels,
        a_pose.points,
        h,
        predicted_landmarks=a_pose_fit.landmarks_,
        true_landmarks=a_pose.landmarks,
    )
    km = KMeansSegmenter(random_state=0).fit(a_pose.points)
    s_km = score_labels(km.labels_, a_pose.labels, a_pose.points, h, clusters=True)
    assert s.left_right_correct
    # k-means is mapped to parts with the truth itself (an oracle); the method
    # separates the parts better (its point accuracy is about the oracle's:
    # see notes/segment.md)
    assert s.miou > s_km.miou
    assert s.median_landmark_error < 0.05


def test_a_slanting_arm_s_underarm_is_in_its_armpit(a_pose, a_pose_fit):
    # the root ring's lowest level point lay 17 cm out along the left arm
    # (on its underside) and the armhole plane through it gave the arm's
    # top to the torso: left upper arm IoU 0.69
    for key in ("fp3", "fp6"):
        error = np.linalg.norm(a_pose_fit.landmarks_[key] - a_pose.landmarks[key])
        assert error < 0.03 * a_pose.meta["stature_m"]
    iou = per_part_iou(a_pose_fit.labels_, a_pose.labels)
    assert min(iou[2], iou[4]) > 0.8


def test_a_level_arm_s_underarm_is_reported_in_its_armpit():
    # the root ring's level point is on the shoulder's top (8% of stature
    # from the armpit); the armhole is still cut through it, but the
    # underarm reported is the armpit's crease
    case, fit = _fit_generated("t_pose", seed=2)
    for key in ("fp3", "fp6"):
        error = np.linalg.norm(fit.landmarks_[key] - case.landmarks[key])
        assert error < 0.04 * case.meta["stature_m"]


def test_landmarks_are_all_there_in_input_coordinates(a_pose, a_pose_fit):
    assert list(a_pose_fit.landmarks_) == list(LANDMARK_KEYS)
    lo, hi = a_pose.points.min(axis=0), a_pose.points.max(axis=0)
    for key, xyz in a_pose_fit.landmarks_.items():
        assert xyz.shape == (3,) and np.all(np.isfinite(xyz))
        assert np.all(xyz >= lo - 0.05) and np.all(xyz <= hi + 0.05), key
        assert 0.0 <= a_pose_fit.confidence_[key] <= 1.0


def test_user_landmarks_override_the_automatic_ones(a_pose, a_pose_fit):
    # swap the names of the hands: the user says the other hand is the left one
    override = {"fp1": a_pose_fit.landmarks_["fp4"], "fp4": a_pose_fit.landmarks_["fp1"]}
    swapped = Segmenter(landmarks=override).fit(a_pose.points)
    assert np.allclose(swapped.landmarks_["fp1"], override["fp1"])
    assert swapped.confidence_["fp1"] == 1.0
    hand_auto = a_pose_fit.labels_ == 1
    # what was the automatic left lower arm is now mostly the right lower arm,
    # and the upper arms follow their hands
    assert np.mean(swapped.labels_[hand_auto] == 3) > 0.8
    upper_auto = a_pose_fit.labels_ == 2
    assert np.mean(swapped.labels_[upper_auto] == 4) > 0.8


def test_swapped_hands_take_their_upper_arms_along_with_hands_on_hips():
    # the upper arms of hands resting on the body come partly from the
    # head's view of the arms, by side: they must follow the user's names too
    case = data_synth.generate_case("hands_on_hips", seed=3)
    auto = Segmenter().fit(case.points)
    override = {"fp1": auto.landmarks_["fp4"], "fp4": auto.landmarks_["fp1"]}
    swapped = Segmenter(landmarks=override).fit(case.points)
    for before, after in ((2, 4), (4, 2)):
        was = auto.labels_ == before
        assert was.sum() > 200
        assert np.mean(swapped.labels_[was] == after) > 0.95, before


def test_held_hands_the_user_gives_stay_held():
    # held hands leave one tip for both, and the other "hand" found is an
    # elbow; the user's two hands, a few centimetres apart, name no sides:
    # they are matched to the elbows as found and kept as landmarks
    case = data_synth.generate_case("hands_joined", seed=3)
    auto = Segmenter().fit(case.points)
    assert auto.diagnostics_["hands_joined"]
    given_back = Segmenter(landmarks={k: auto.landmarks_[k] for k in ("fp1", "fp4")})
    assert np.array_equal(given_back.fit(case.points).labels_, auto.labels_)
    true_hands = {k: case.landmarks[k] for k in ("fp1", "fp4")}
    fit = Segmenter(landmarks=true_hands).fit(case.points)
    assert fit.diagnostics_["hands_joined"]
    for key in true_hands:
        assert np.allclose(fit.landmarks_[key], true_hands[key])
    # as well segmented as the automatic hands (0.73 when the two fixed the sides)
    assert np.mean(fit.labels_ == case.labels) > np.mean(auto.labels_ == case.labels) - 0.02


def _true_landmarks_fit(pose, seed, keys):
    """A case, its accuracy automatic, and its accuracy with its true ``keys`` given."""
    case, auto = _fit_generated(pose, seed)
    user = Segmenter(landmarks={key: case.landmarks[key] for key in keys}).fit(case.points)
    return case, np.mean(auto.labels_ == case.labels), np.mean(user.labels_ == case.labels), user


def test_the_user_s_elbows_on_hands_resting_on_the_hips_are_peeled_as_spilled_arms():
    # the hands' balls cross the contact onto the hips; the user's elbows
    # are kept to their ellipses like the automatic ones (0.42 when balls
    # from the hands took the thighs)
    _, auto, user, _ = _true_landmarks_fit("hands_on_hips", 3, ("fp2", "fp5"))
    assert user > auto  # 0.908 and 0.847


def test_held_hands_stay_held_with_the_user_s_elbows():
    case, auto, user, fit = _true_landmarks_fit("hands_joined", 3, ("fp2", "fp5"))
    assert fit.diagnostics_["hands_joined"]  # the near "hand" was left an elbow
    assert user > auto  # 0.942 and 0.924 (0.795 not held)
    for key in ("fp2", "fp5"):
        assert np.allclose(fit.landmarks_[key], case.landmarks[key])


@pytest.mark.parametrize("pose, seed", [("a_pose", 1), ("walking", 1), ("squat", 3)])
def test_the_user_s_perineum_keeps_the_thighs_roots_and_tops(pose, seed):
    # the thighs still end at their root rings and, standing, at their
    # oblique tops: without them the true perineum cost 0.019, 0.025 and
    # 0.051 of the automatic accuracy
    _, auto, user, _ = _true_landmarks_fit(pose, seed, ("fp11",))
    assert user > auto - 0.005


def test_crossed_arms_name_each_hand_by_its_own_arm():
    # each hand lies on the other arm's side, and its rings spill onto
    # that arm's root: named by the roots, both hands swap
    case = data_synth.generate_case("arms_crossed", seed=1)
    fit = Segmenter().fit(case.points)
    assert fit.diagnostics_["arms_crossed"]
    for key in ("fp1", "fp4"):
        assert np.linalg.norm(fit.landmarks_[key] - case.landmarks[key]) < 0.05, key


def test_a_crossed_arm_s_elbow_is_not_the_other_hand_grasping_its_upper_arm():
    # the head's branch down the right upper arm turned onto the left hand,
    # which grasps it, and its bend there was taken for the right elbow
    # (seed 8888 case_040: right elbow 0.235 m off, right upper arm IoU 0.1)
    shape = {"sex": "female", "girth": 1.001}
    case = data_synth.generate_case(
        "arms_crossed", 1264824177, up="y", floor=True, n_cameras=8, shape=shape
    )
    fit = Segmenter().fit(case.points)
    assert fit.diagnostics_["arms_crossed"]
    elbow = fit.landmarks_["fp5"]
    assert np.linalg.norm(elbow - fit.landmarks_["fp1"]) > 0.1  # 0.01 before
    assert np.linalg.norm(elbow - case.landmarks["fp5"]) < 0.2  # 0.14; 0.235 before
    s = score_labels(fit.labels_, case.labels, case.points, case.meta["stature_m"])
    assert s.part_iou["right_upper_arm"] > 0.35  # 0.49; 0.10 before


def test_a_heavy_arm_held_forward_keeps_the_flesh_round_its_root():
    # the armhole planes left the left upper arm's flesh over the armpit's
    # corner to the torso (seed 8888 case_032: left upper arm IoU 0.34)
    shape = {"sex": "male", "girth": 1.295}
    case = data_synth.generate_case("arms_forward", 847250449, n_cameras=6, shape=shape)
    fit = Segmenter().fit(case.points)
    s = score_labels(fit.labels_, case.labels, case.points, case.meta["stature_m"])
    assert s.part_iou["left_upper_arm"] > 0.5  # 0.68


def test_held_hands_go_each_to_its_own_arm():
    # one tip stands for both hands, and the nearer arm's ball took most of
    # both (seed 17171 case_003: lower arms IoU 0.65 and 0.66)
    shape = {"sex": "female", "girth": 0.852}
    case = data_synth.generate_case(
        "hands_joined", 2138231638, units="mm", up="y", n_cameras=8, shape=shape
    )
    fit = Segmenter().fit(case.points)
    assert fit.diagnostics_["hands_joined"]
    s = score_labels(fit.labels_, case.labels, case.points, case.meta["stature_m"] * 1000)
    for part in ("left_lower_arm", "right_lower_arm"):
        assert s.part_iou[part] > 0.75, part  # 0.90 and 0.83


def test_heavy_arms_pressed_to_the_sides_keep_their_upper_arms():
    # the hands' rings and the arm branches met the torso where the contact
    # ends, 0.12 and 0.14 m from the true underarms, and the armholes gave
    # both upper arms to the torso (seed 8888 case_035: IoU 0.12 and 0.15)
    shape = {"sex": "male", "girth": 1.344}
    case = data_synth.generate_case(
        "arms_down", 1181113083, units="mm", up="y", outliers=True, n_cameras=8, shape=shape
    )
    fit = Segmenter().fit(case.points)
    assert sorted(fit.diagnostics_["hanging_underarms_moved"]) == ["fp3", "fp6"]
    s = score_labels(fit.labels_, case.labels, case.points, case.meta["stature_m"] * 1000)
    for part in ("left_upper_arm", "right_upper_arm"):
        assert s.part_iou[part] > 0.45, part  # 0.74 and 0.56
    assert np.mean(fit.labels_ == case.labels) > 0.88  # 0.904; 0.835 before


def test_hands_on_the_hips_of_a_heavy_body_are_the_hands_on_their_own_sides():
    # the left elbow, held out and found at more diffusion times than the
    # hand, was taken for the left hand (0.26 of stature off); with the
    # hands found, their rings spilled over the hips past the midline and
    # the forearms seemed to cross (seed 37373 case_059)
    shape = {"sex": "female", "girth": 1.28}
    case = data_synth.generate_case(
        "hands_on_hips", 104354273, units="mm", up="y", n_cameras=6, shape=shape
    )
    fit = Segmenter().fit(case.points)
    stature = case.meta["stature_m"] * 1000
    for key in ("fp1", "fp4"):  # 0.03 of stature each
        assert np.linalg.norm(fit.landmarks_[key] - case.landmarks[key]) < 0.08 * stature, key
    assert not fit.diagnostics_["arms_crossed"]


def test_a_candidate_cut_off_the_body_by_creases_stands_on_its_nearest_node():
    # nodes 0-2 are the body, 3 a toe's tip parted from it, 4 a speck far off
    work = np.array([[0.0, 0, 0], [0.02, 0, 0], [0.04, 0, 0], [0.07, 0, 0], [0.5, 0, 0]])
    alive = np.array([True, True, True, False, False])
    pool, persistence = _live_candidates(work, [0, 3, 4], [1.0, 0.5, 0.25], alive)
    assert pool.tolist() == [0, 2]
    assert persistence.tolist() == [1.0, 0.5]


def test_a_foot_whose_tip_is_cut_off_by_creases_is_still_a_foot():
    # the back foot's HKS candidate lay on six nodes off the main component;
    # dropped, a knee took the foot's place and both feet refined to one
    # (seed 45454 case_005: accuracy 0.456)
    shape = {"sex": "female", "girth": 1.374}
    case = data_synth.generate_case("walking", 760746322, units="mm", n_cameras=4, shape=shape)
    fit = Segmenter().fit(case.points)
    for key in ("fp7", "fp9"):  # on its own foot (79 and 9 mm), not the other (1 m off)
        assert np.linalg.norm(fit.landmarks_[key] - case.landmarks[key]) < 100.0, key
    assert np.mean(fit.labels_ == case.labels) > 0.85  # 0.911


def test_a_squat_deeper_than_tall_is_stood_up_by_its_head_and_feet():
    shape = {"stature_m": 1.8439, "sex": "female", "girth": 1.34}
    case = data_synth.generate_case("squat", seed=1396169859, units="mm", shape=shape)
    # the premise: this squat's longest extent is not its height
    assert prepare_scan(case.points).up_axis != "z"
    fit = Segmenter().fit(case.points)
    assert fit.prepared_.up_axis == "z"
    assert fit.prepared_.diagnostics["up_guessed"] == "head_over_feet"
    s = score_labels(fit.labels_, case.labels, case.points, case.meta["stature_m"] * 1000)
    assert s.accuracy > 0.6  # 0.25 read lying on its back


def test_a_squat_whose_arms_pass_for_legs_is_stood_on_the_axis_where_the_feet_lie_farthest():
    # under its longest extent (z; the true up is y) the head stood over the
    # feet at 0.96, the arms held forward taken for the legs, and the guess
    # was kept; under y it stands at 0.99 (seed 45454 case_020: 0.136)
    shape = {"sex": "male", "girth": 1.295}
    case = data_synth.generate_case(
        "squat", 2052137635, up="y", outliers=True, n_cameras=7, shape=shape
    )
    assert prepare_scan(case.points).up_axis == "z"  # the premise
    fit = Segmenter().fit(case.points)
    assert fit.prepared_.up_axis == "y"
    assert np.mean(fit.labels_ == case.labels) > 0.7  # 0.819


def test_a_seated_body_is_not_stood_on_its_knees():
    # under x (its front) the knees held forward stand over the feet at
    # 0.973, better than the head under the true z (0.957), and the body
    # was taken lying on its back: accuracy 0.19; the head, under x 0.85 of
    # the way up the body, is the top under z
    case = data_synth.generate_case("sitting", seed=12)
    assert prepare_scan(case.points).up_axis == "z"  # the premise: the guess is right
    fit = Segmenter().fit(case.points)
    assert fit.prepared_.up_axis == "z"
    assert np.mean(fit.labels_ == case.labels) > 0.8  # 0.94


def test_an_upright_guess_is_kept(a_pose_fit):
    assert a_pose_fit.prepared_.diagnostics["up_guessed"] == "longest_axis"
    assert a_pose_fit.prepared_.up_axis == "z"


def test_a_standing_person_s_thighs_reach_up_the_groin_crease(a_pose, a_pose_fit):
    # the thigh's top is an oblique plane, higher at the front and the
    # hip's side; cut at the foot's ring and a ball round the root, this
    # case's thighs measured IoU 0.82 and 0.69
    s = score_labels(a_pose_fit.labels_, a_pose.labels, a_pose.points, a_pose.meta["stature_m"])
    assert np.mean([s.part_iou["left_thigh"], s.part_iou["right_thigh"]]) > 0.78


def test_legs_named_against_their_sides_keep_their_thigh_tops(a_pose, a_pose_fit):
    # the user swaps the feet's names: each thigh is still cut at the
    # plane on its own side of the crotch, so the swapped thighs measure as
    # well against the swapped truth
    override = {"fp7": a_pose_fit.landmarks_["fp9"], "fp9": a_pose_fit.landmarks_["fp7"]}
    swapped = Segmenter(landmarks=override).fit(a_pose.points)
    assert np.mean(swapped.labels_[a_pose_fit.labels_ == 6] == 8) > 0.95  # 0.83 if cut by name
    truth = a_pose.labels.copy()
    truth[a_pose.labels == 6], truth[a_pose.labels == 8] = 8, 6
    truth[a_pose.labels == 5], truth[a_pose.labels == 7] = 7, 5
    s = score_labels(swapped.labels_, truth, a_pose.points, a_pose.meta["stature_m"])
    assert np.mean([s.part_iou["left_thigh"], s.part_iou["right_thigh"]]) > 0.78


def test_a_squat_s_thighs_leave_the_buttocks_to_the_lower_torso():
    # a bent hip's thigh is not cut at the oblique thigh-top plane: it
    # would take the buttock and belly (0.66 of the lower torso with it)
    case = data_synth.generate_case("squat", seed=2)
    fit = Segmenter().fit(case.points)
    lower_torso = case.labels == 9
    assert np.isin(fit.labels_[lower_torso], (6, 8)).mean() < 0.3


def test_a_squat_s_thighs_keep_off_the_chest_they_fold_against():
    # the thighs' balls grew across the contact onto the chest: 13% of the
    # upper torso went to the thighs
    case = data_synth.generate_case("squat", seed=2)
    fit = Segmenter().fit(case.points)
    assert np.isin(fit.labels_[case.labels == 10], (6, 8)).mean() < 0.1


#: the stick person with its thighs pressed together from the knees (z = 0.5)
#: to the hips, shins apart, feet pointing forward (-y)
PRESSED_THIGHS = (
    SEGMENTS[:3]
    + SEGMENTS[5:]
    + [((s * 0.066, 0, 0.9), (s * 0.066, 0, 0.5), 0.07) for s in (-1, 1)]
    + [((s * 0.066, 0, 0.5), (s * 0.16, 0, 0.1), 0.06) for s in (-1, 1)]
    + [((s * 0.16, 0, 0.1), (s * 0.16, -0.15, 0.04), 0.04) for s in (-1, 1)]
)


def test_a_leg_root_is_not_sought_where_pressed_thighs_spill_the_rings():
    prepared = prepare_scan(capsule_surface(40000, PRESSED_THIGHS, seed=4), units="m", up="z")
    points = prepared.to_input(prepared.working_points)
    graph = geodesic_graph(points)
    foot = int(np.argmin(points[:, 1] + 0.01 * points[:, 0]))  # the right foot's toes
    d_foot = geodesic_distances(graph, foot)
    floor = _leg_root_floor(d_foot[int(np.argmax(points[:, 2]))])
    # the rings spread onto the other thigh at the knee and looked like a root
    assert limb_profile(points, d_foot, foot, "leg").root_centre[2] < 0.55
    rooted = limb_profile(points, d_foot, foot, "leg", floor)
    assert rooted.root_distance > floor - 0.02 and rooted.root_centre[2] > 0.55  # one ring
    # the floor is a share of the way to the head, never below the usual one
    assert _leg_root_floor(2.0) == pytest.approx(LEG_HEAD_SHARE * 2.0)
    assert _leg_root_floor(0.1) == _leg_root_floor(np.inf) == MIN_ROOT_DISTANCE["leg"]


def test_legs_with_thighs_pressed_together_are_named_by_their_knees():
    # past the leg-root floor, the root rings of pressed thighs wrap both
    # thighs and their centres lie across the midline: the legs came out
    # swapped (the person's left is +x, the hand there was named right)
    fit = Segmenter(units="m", up="z").fit(capsule_surface(40000, PRESSED_THIGHS, seed=0))
    assert fit.landmarks_["fp1"][0] > 0.5
    assert fit.landmarks_["fp7"][0] > 0.1 and fit.landmarks_["fp9"][0] < -0.1
    assert fit.landmarks_["fp8"][0] > 0.0 > fit.landmarks_["fp10"][0]


def test_heavy_thighs_pressed_together_keep_the_crotch_below_the_waist():
    # both legs' root rings wrap the two thighs, off the midline: the points
    # equidistant from the feet between those "hips" ran up to the neck, and
    # the torso and legs took the wrong parts (accuracy 0.40)
    case, fit = _fit_generated(
        "arms_forward", 1854581558, units="mm", n_cameras=4, shape={"sex": "female", "girth": 1.318}
    )
    up = np.asarray(case.meta["up_vector"], float)
    assert fit.landmarks_["fp11"] @ up < case.landmarks["fp12"] @ up
    assert np.mean(fit.labels_ == case.labels) > 0.7


def test_a_seated_body_keeps_its_true_up_axis_when_hks_misses_a_tip():
    # with Z up, HKS's own candidates held four separate tips: the up-axis
    # test took that for "no head over the feet" and turned the body on
    # its back (Y up), where the wrong tips it found passed (accuracy 0.14);
    # the segmentation's own fallback (the far points) finds the head over
    # the feet with Z up
    case, fit = _fit_generated(
        "sitting", 212973803, units="m", n_cameras=8, shape={"sex": "female", "girth": 1.316}
    )
    assert fit.prepared_.up_axis == "z"
    assert np.mean(fit.labels_ == case.labels) > 0.7


def test_a_straight_leg_s_swerving_rings_near_the_crotch_are_no_knee():
    # the right leg's ring centres turn by 31 degrees high on the thigh: read
    # as a bend, that knee sat 0.11 of stature up the thigh
    shape = {
        "stature_m": 1.8789,
        "sex": "female",
        "girth": 0.943,
        "shoulders": 1.0278,
        "hips": 0.9445,
    }
    case = data_synth.generate_case("t_pose", seed=689079654, shape=shape, up="y", floor=True)
    fit = Segmenter().fit(case.points)
    for key in ("fp8", "fp10"):
        error = np.linalg.norm(fit.landmarks_[key] - case.landmarks[key]) / shape["stature_m"]
        assert error < 0.03, (key, error)


def test_a_straight_knee_lies_a_share_of_the_way_from_the_toes_to_the_crown():
    # a heavy body's straight legs: at the share of the toes-to-root length,
    # the knees were 0.016 and 0.017 of stature off
    shape = {"stature_m": 1.772, "sex": "male", "girth": 1.311, "shoulders": 0.9867, "hips": 0.9683}
    case = data_synth.generate_case("arm_raised", seed=78017617, shape=shape, units="mm")
    fit = Segmenter().fit(case.points)
    for key in ("fp8", "fp10"):
        error = np.linalg.norm(fit.landmarks_[key] - case.landmarks[key]) / (
            1000 * shape["stature_m"]
        )
        assert error < 0.012, (key, error)
    # with the head out of reach the leg's own length decides
    assert _straight_knee_distance(np.inf) is None
    assert _straight_knee_distance(2.0) == pytest.approx(KNEE_HEAD_SHARE * 2.0)


def test_a_straight_knee_s_share_is_the_one_measured_on_standing_legs():
    # at the old share (0.33, measured with earlier tips) this crossed-arms
    # case's right knee sat 0.016 of stature high
    case, fit = _fit_generated("arms_crossed", seed=3)
    error = np.linalg.norm(fit.landmarks_["fp10"] - case.landmarks["fp10"])
    assert error < 0.01 * case.meta["stature_m"]


def test_a_squat_s_folded_thighs_are_no_hips_for_the_waist():
    # thighs folded up beside the belly, counted in the girths, took this
    # waist 0.19 of the perineum-to-neck axis low
    case = data_synth.generate_case("squat", seed=2)
    fit = Segmenter().fit(case.points)
    axis = case.landmarks["fp13"] - case.landmarks["fp11"]
    offset = (fit.landmarks_["fp12"] - case.landmarks["fp12"]) @ axis / (axis @ axis)
    assert abs(offset) < 0.05, offset


def test_held_hands_with_no_underarm_to_be_found_aim_at_the_usual_ones():
    # a heavy body holding hands: the rings of both arms spill low and both
    # arm branches start on the back's midline; peeled towards those, the
    # right upper arm took the torso (accuracy 0.72, 0.32 in its dataset)
    shape = {"stature_m": 1.796, "sex": "male", "girth": 1.367, "shoulders": 1.0302, "hips": 1.0292}
    case = data_synth.generate_case("hands_joined", seed=1322521426, shape=shape, outliers=True)
    fit = Segmenter().fit(case.points)
    assert fit.diagnostics_["usual_underarms"]
    assert np.mean(fit.labels_ == case.labels) > 0.8
    # the user's underarms are kept all the same
    given = {key: case.landmarks[key] for key in ("fp3", "fp6")}
    user = Segmenter(landmarks=given).fit(case.points)
    for key, xyz in given.items():
        assert np.allclose(user.landmarks_[key], xyz)


def test_a_spilled_elbow_lies_out_at_its_own_side():
    # perineum to neck 0.6 m up z, the person's left +x: an elbow lies at
    # least 0.15 x 0.6 = 0.09 m out on its own side, not on the belly
    positions = {"fp11": np.array([0.0, 0.0, 0.8]), "fp13": np.array([0.0, 0.0, 1.4])}
    left = np.array([1.0, 0.0, 0.0])
    elbow = np.array([0.2, 0.05, 1.05])
    assert _beside_torso(elbow, positions, left)
    assert not _beside_torso(elbow, positions, -left)  # the right arm's
    assert not _beside_torso(np.array([0.03, 0.2, 1.0]), positions, left)  # the belly's front
    assert _beside_torso(np.array([0.03, 0.2, 1.0]), positions, None)  # no test asked


def test_a_forearm_from_a_hand_on_the_hip_is_no_torso_beside_the_arm():
    # the hand joins the forearm to the torso's rings, which took 75% of it
    # as the torso beside the arm (left lower arm IoU 0.23)
    case, fit = _fit_generated(
        "hands_on_hips", 1084941600, floor=True, n_cameras=6, shape={"sex": "male", "girth": 0.949}
    )
    assert per_part_iou(fit.labels_, case.labels)[1] > 0.45


def test_a_squat_s_thighs_stay_no_arm_beside_the_belly():
    # the folded thighs stand out past the torso's surface too, but lie
    # nearer a foot than the crotch: without that the lower arm resting on
    # them took 7.5% of the legs
    case, fit = _fit_generated(
        "squat",
        1361365402,
        units="mm",
        up="y",
        floor=True,
        n_cameras=8,
        shape={"sex": "female", "girth": 1.063},
    )
    assert _share_labelled(case, fit, [5, 6, 7, 8], [1, 2, 3, 4]) < 0.05


def test_a_straight_arm_s_hand_on_the_thigh_keeps_its_elbow_a_forearm_up():
    # a slim arm hanging against the side: its hand's rings spill onto the
    # thigh, no arm branch parts it from the torso, and the ring a forearm
    # from the hand lies on the hip: the elbow stayed at the spilled root,
    # 0.13 of stature down the forearm (right lower arm IoU 0.53)
    case, fit = _fit_generated(
        "arms_down", 1151049020, n_cameras=7, shape={"sex": "female", "girth": 0.763}
    )
    error = np.linalg.norm(fit.landmarks_["fp5"] - case.landmarks["fp5"])
    assert error < 0.06 * case.meta["stature_m"]
    assert per_part_iou(fit.labels_, case.labels)[3] > 0.7


def test_held_hands_resting_on_a_heavy_belly_leave_it_to_the_torso():
    # the lower arms took 12.6% of the torso, most of it the belly under them
    case, fit = _fit_generated(
        "hands_joined",
        1224846224,
        outliers=True,
        n_cameras=4,
        shape={"sex": "male", "girth": 1.259},
    )
    assert _share_labelled(case, fit, [9, 10], [1, 3]) < 0.08


def test_heavy_arms_resting_on_the_sides_leave_them_to_the_torso():
    # the upper arms took 18% of the torso, its sides under them
    case, fit = _fit_generated(
        "arms_down", 1404150835, up="y", n_cameras=5, shape={"sex": "female", "girth": 1.333}
    )
    assert _share_labelled(case, fit, [9, 10], [2, 4]) < 0.12


def test_the_torso_s_surface_below_an_underarm_goes_back_from_that_arm():
    # perineum to neck up z; the left underarm at z 1.3, the right at 1.2
    positions = {
        "fp11": np.array([0.0, 0, 0.8]),
        "fp13": np.array([0.0, 0, 1.4]),
        "fp3": np.array([0.2, 0, 1.3]),
        "fp6": np.array([-0.2, 0, 1.2]),
    }
    work = np.array([[0.15, 0, z] for z in (1.25, 1.35, 1.15, 1.25)] + [[-0.15, 0, 1.1]])
    labels = np.array([2, 2, 1, 4, 4])
    surface = np.array([True, True, True, True, False])
    remaining = np.zeros(5, dtype=bool)
    _release_torso_surface(work, labels, remaining, surface, positions)
    # below fp3: parts 1 and 2 go; above it (the deltoid) stays; part 4 is
    # above fp6; the last node is no torso surface
    assert labels.tolist() == [0, 2, 0, 4, 4]
    assert remaining.tolist() == [True, False, True, False, False]


def test_a_walking_arm_leaves_the_torso_s_side_below_its_underarm():
    # the right upper arm's branch and armhole took the side of the chest
    # under it: 17.5% of the torso went to the upper arms
    case, fit = _fit_generated(
        "walking",
        1598227483,
        units="mm",
        up="y",
        n_cameras=6,
        shape={"sex": "female", "girth": 0.861},
    )
    assert _share_labelled(case, fit, [9, 10], [2, 4]) < 0.155


def test_heavy_forearms_resting_on_the_sides_stay_lower_arm():
    # the peeling kept the forearm off the torso's surface and the hip under
    # the hand, and stopped short: the right lower arm's IoU was 0.38
    case, fit = _fit_generated(
        "arms_down",
        980776137,
        units="mm",
        up="y",
        outliers=True,
        n_cameras=8,
        shape={"sex": "male", "girth": 1.386},
    )
    assert per_part_iou(fit.labels_, case.labels)[3] > 0.6


def test_held_hands_in_front_of_the_belly_stay_lower_arm():
    # the spilled arms' ellipses left a held hand to the lower torso: the
    # left lower arm's IoU was 0.40
    case, fit = _fit_generated(
        "hands_joined",
        1715950549,
        floor=True,
        outliers=True,
        n_cameras=8,
        shape={"sex": "male", "girth": 1.022},
    )
    assert per_part_iou(fit.labels_, case.labels)[1] > 0.5


def test_crossed_arms_with_both_roots_on_the_chest_are_named_by_their_forearms():
    # both hands' rings spill onto the chest, so neither root gives an
    # underarm: the hands swap all the same, towards the usual underarms
    case = data_synth.generate_case("arms_crossed", seed=2)
    fit = Segmenter().fit(case.points)
    assert fit.diagnostics_["arms_crossed"] and fit.diagnostics_["usual_underarms"]
    for key in ("fp1", "fp4"):
        assert np.linalg.norm(fit.landmarks_[key] - case.landmarks[key]) < 0.05, key
    assert fit.confidence_["fp3"] == fit.confidence_["fp6"] == 0.0


def test_unknown_override_key_is_refused(a_pose):
    from pcseg.errors import InputError

    with pytest.raises(InputError, match="unknown landmark"):
        Segmenter(landmarks={"fp99": np.zeros(3)}).fit(a_pose.points)


def test_millimetres_give_a_consistent_result(a_pose, a_pose_fit):
    """The same body in millimetres: sides, landmarks and accuracy agree.

    (The working subsample is not bit-identical across units, so boundary
    points may move; the result must not.)
    """
    mm = Segmenter().fit(a_pose.points * 1000.0)
    h = a_pose.meta["stature_m"]
    s_m = score_labels(a_pose_fit.labels_, a_pose.labels, a_pose.points, h)
    s_mm = score_labels(mm.labels_, a_pose.labels, a_pose.points, h)
    assert s_mm.left_right_correct and s_m.left_right_correct
    assert abs(s_m.accuracy - s_mm.accuracy) < 0.06
    gaps = [
        np.linalg.norm(mm.landmarks_[k] / 1000.0 - a_pose_fit.landmarks_[k]) / h
        for k in LANDMARK_KEYS
    ]
    assert np.median(gaps) < 0.03


def test_nan_points_are_background(a_pose):
    pts = a_pose.points.copy()
    pts[::200] = np.nan
    fit = Segmenter().fit(pts)
    assert np.all(fit.labels_[::200] == 0)
    assert np.all(fit.labels_[np.all(np.isfinite(pts), axis=1) & (a_pose.labels > 0)] > 0)


def test_a_sphere_is_flagged_as_doubtful():
    """Not a person: the method still labels every point, and says it is unsure."""
    i = np.arange(3000) + 0.5
    phi, theta = np.arccos(1 - 2 * i / 3000), np.pi * (1 + 5**0.5) * i
    ball = np.column_stack([np.cos(theta) * np.sin(phi), np.sin(theta) * np.sin(phi), np.cos(phi)])
    fit = Segmenter(units="m").fit(ball)
    assert fit.labels_.shape == (3000,)
    assert any("low landmark confidence" in w for w in fit.diagnostics_["warnings"])


def test_a_clear_case_has_no_warning(a_pose_fit):
    assert a_pose_fit.diagnostics_["warnings"] == []


def test_a_missed_foot_is_found_among_the_far_points():
    # HKS found one foot only; the lowest other candidate, on the thigh, lies
    # far nearer the head than the foot does, so the far points are added
    work = prepare_scan(capsule_surface(40000, seed=7), units="m", up="z").working_points
    graph = geodesic_graph(work)
    alive = largest_components(graph, min_share=0.0) == 0
    near = lambda xyz: int(np.argmin(np.linalg.norm(work - xyz, axis=1)))  # noqa: E731
    top, toe, thigh = int(np.argmax(work[:, 2])), near([0.12, 0, 0]), near([-0.1, -0.07, 0.6])
    candidates = [top, near([0.79, 0, 1.4]), near([-0.79, 0, 1.4]), toe, thigh]
    diagnostics = {}
    _, landmarks, _ = _locate_and_peel(work, graph, alive, candidates, [1.0] * 5, {}, diagnostics)
    assert "nearer the head" in diagnostics["extremity_fallback"]
    feet = sorted(landmarks[key][0] for key in ("fp7", "fp9"))
    assert feet[0] < -0.05 and feet[1] > 0.05
    assert max(landmarks[key][2] for key in ("fp7", "fp9")) < 0.1
