"""Side views of object scans: what a camera beside the plant sees, and what it cannot."""

import numpy as np
import pytest

from perception.leaf.readers.views import side_view


def _two_sheets(rng) -> tuple[np.ndarray, np.ndarray]:
    """Two vertical 10 x 10 cm sheets 6 cm apart at x = -0.03 and +0.03 (z up), and their ids."""
    yz = rng.uniform([-0.05, 0.0], [0.05, 0.1], (4000, 2))
    near = np.column_stack([np.full(2000, 0.03), yz[:2000]])
    far = np.column_stack([np.full(2000, -0.03), yz[2000:]])
    return np.vstack([near, far]), np.repeat([0, 1], 2000)


def test_the_camera_sees_the_near_sheet_and_not_the_hidden_one():
    points, sheet = _two_sheets(np.random.default_rng(0))
    view = side_view(points, azimuth=0.0, distance=0.35)  # on +x, looking toward -x
    seen = sheet[view.index]
    assert (seen == 0).mean() > 0.9 and (sheet == 0).sum() * 0.9 < (seen == 0).sum()
    assert np.median(view.points[seen == 0, 2]) == pytest.approx(0.35 - 0.03, abs=0.002)
    behind = side_view(points, azimuth=180.0, distance=0.35)
    assert (sheet[behind.index] == 1).mean() > 0.9  # without the z-buffer: 0.5


def test_the_view_is_level_with_up_as_minus_y():
    points, _ = _two_sheets(np.random.default_rng(1))
    view = side_view(points, azimuth=90.0, distance=0.35)  # edge-on: both sheets seen
    top = points[view.index, 2] > 0.08
    assert view.points[top, 1].mean() < view.points[~top, 1].mean()
    R = view.T_scan_camera[:3, :3]
    assert np.allclose(R.T @ R, np.eye(3)) and np.linalg.det(R) == pytest.approx(1.0)


@pytest.mark.parametrize("points, distance, words", [
    (np.zeros((1, 3)), 0.35, "N >= 2"), (np.zeros((5, 2)), 0.35, "N >= 2"),
    (np.zeros((5, 3)), 0.0, "distance"), (np.zeros((5, 3)), float("nan"), "distance")])
def test_bad_views_are_named(points, distance, words):
    with pytest.raises(ValueError, match=words):
        side_view(points, 0.0, distance)


@pytest.mark.slow
def test_a_real_seedling_shows_each_leaf_from_some_side_and_no_side_shows_all_of_it():
    from benchmarks.perception.real_data import DEFAULT_DATA, SIDE_AZIMUTHS, SIDE_DISTANCE
    from benchmarks.perception.real_data import _seedling_labels as seedling_labels

    folder = DEFAULT_DATA / "maize-polycam"
    if not folder.is_dir():
        pytest.skip(f"real data absent: no {folder} (../shared/data beside the repository)")
    points, labels, _ = seedling_labels(folder, "19")
    seen = [side_view(points, a, SIDE_DISTANCE).index for a in SIDE_AZIMUTHS]
    assert all(0.1 * len(points) < len(s) < 0.7 * len(points) for s in seen)
    for leaf in (1, 2, 3, 4):
        assert max(np.count_nonzero(labels[s] == leaf) for s in seen) >= 20


@pytest.mark.slow
def test_a_real_seedling_from_the_side_is_followed_from_its_lowest_point():
    from benchmarks.perception.real_data import DEFAULT_DATA, SIDE_AZIMUTHS, SIDE_DISTANCE
    from benchmarks.perception.real_data import _seedling_labels as seedling_labels
    from perception.leaf import DetectorConfig, detect_leaves
    from perception.leaf.scoring.labelled import owners_by_points, tally

    folder = DEFAULT_DATA / "maize-polycam"
    if not folder.is_dir():
        pytest.skip(f"real data absent: no {folder} (../shared/data beside the repository)")
    above = DetectorConfig.for_crop("maize")  # the base is the deepest point
    level = above.with_(plant_down=(0.0, 1.0, 0.0))
    scores: dict[str, list] = {"above": [], "level": []}
    for plant in ("19", "20"):
        points, labels, _ = seedling_labels(folder, plant)
        for azimuth in SIDE_AZIMUTHS:
            view = side_view(points, azimuth, SIDE_DISTANCE)
            for name, config in (("above", above), ("level", level)):
                found = detect_leaves(view.points, None, config)
                owners = owners_by_points(found, view.points, labels[view.index]) if found else []
                scores[name].append(tally(owners, [d.n_points for d in found], [1, 2, 3, 4], {0}))
    found = {name: sum(s.found for s in v) for name, v in scores.items()}
    assert found["level"] >= found["above"] + 3  # 25 and 21 of 32 when measured
    assert sum(s.on_stalk for s in scores["level"]) == 0
