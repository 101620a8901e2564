"""Strap leaves followed along their branch; the stalk is no leaf; the work stays bounded."""

import numpy as np
import pytest
from scipy.spatial import cKDTree

from perception.leaf import DetectorConfig, detect_leaves, detect_leaves_traced
from perception.leaf.readers.conventions import choose_frame
from perception.leaf.scoring.labelled import owners_by_points, tally
from perception.leaf.split.branches import follow_branches


def _plant(rng, leaves=3, length=0.30, width=0.03, step=0.002):
    """A z-up scan: a stalk 2 cm across and strap leaves arching away from it, labelled.

    The stalk ends where its last leaf leaves it, as a grass's ends in its youngest leaves.
    """
    z = np.arange(0.0, 0.1 * leaves + 0.01, step)
    angle = np.arange(0.0, 2 * np.pi, step / 0.01)
    zz, aa = np.meshgrid(z, angle)
    stalk = np.column_stack([0.01 * np.cos(aa.ravel()), 0.01 * np.sin(aa.ravel()), zz.ravel()])
    parts, labels = [stalk], [np.zeros(len(stalk), int)]
    for k in range(leaves):
        phi, h0 = 2.4 * k, 0.1 + 0.1 * k
        s, t = np.meshgrid(np.arange(0.0, length, step), np.arange(-width / 2, width / 2, step))
        s, t = s.ravel(), t.ravel()
        radial = 0.012 + 0.9 * s
        out = np.array([np.cos(phi), np.sin(phi)])
        across = np.array([-np.sin(phi), np.cos(phi)])
        xy = radial[:, None] * out + t[:, None] * across
        height = h0 + 0.6 * s - 1.6 * s**2  # up, then arching down
        leaf = np.column_stack([xy, height]) + rng.normal(0, 0.0004, (len(s), 3))
        parts.append(leaf)
        labels.append(np.full(len(leaf), k + 1))
    return np.vstack(parts), np.concatenate(labels)


def test_each_strap_leaf_is_one_detection_and_the_stalk_none():
    points, labels = _plant(np.random.default_rng(0))
    choice = choose_frame(points, frame="scan")
    cam = choice.apply(points)
    config = DetectorConfig.for_crop("maize")
    config = config.with_(cut=config.cut.__class__(max_distance=float(cam[:, 2].max()) + 0.05))
    found = detect_leaves(cam, None, config)
    score = tally(owners_by_points(found, cam, labels), [d.n_points for d in found],
                  [1, 2, 3], {0})
    assert score.found == 3 and score.duplicates == 0 and score.on_stalk == 0
    for det in found:
        assert det.dimensions[0] > 0.25  # the arch's own length, not a chord or a piece


def test_the_avocado_splitter_would_cut_the_same_leaves():
    points, _ = _plant(np.random.default_rng(0))
    cam = choose_frame(points, frame="scan").apply(points)
    config = DetectorConfig().with_(cut=DetectorConfig().cut.__class__(max_distance=1.2))
    assert all(d.dimensions[0] < 0.21 for d in detect_leaves(cam, None, config))


def test_a_floor_filling_the_frame_is_bounded_and_says_so():
    rng = np.random.default_rng(0)
    u, v = np.meshgrid(np.linspace(-0.5, 0.5, 700), np.linspace(-0.3, 0.3, 420))
    floor = np.column_stack([u.ravel(), v.ravel(), 0.5 + 0.01 * np.sin(40 * u.ravel())
                             + rng.normal(0, 0.001, u.size)])
    trace = detect_leaves_traced(floor, None, DetectorConfig(max_points=60_000))
    assert trace.capped and trace.counts["voxel"] <= 60_000
    assert trace.settings["voxel_m"] > 0.003


@pytest.mark.parametrize("limit, key", [({"max_split_work": 500}, "max_split_work"),
                                        ({"max_split_rounds": 1}, "max_split_rounds"),
                                        ({"split_points": 200}, "split on")])
def test_the_splitter_stops_at_its_limits_and_reports_them(limit, key):
    import leaf_clouds as lc

    _, frame = lc.whorl_frame(0)
    trace = detect_leaves_traced(frame.points, frame.colors, DetectorConfig().with_(**limit))
    assert any(key in k for k in trace.capped)


def test_the_plant_base_is_where_gravity_points():
    # A level camera's view (y down) of a stem 12 cm tall and a leaf leaving its top backwards.
    stem = np.column_stack([np.zeros(60), np.linspace(0.0, 0.12, 60), np.full(60, 0.4)])
    leaf = np.column_stack([np.zeros(60), np.zeros(60), np.linspace(0.402, 0.52, 60)])
    points = np.vstack([stem, leaf])
    pairs = cKDTree(points).query_pairs(0.0035, output_type="ndarray")
    level = follow_branches(points, pairs, 0.004, 5, 0.01, down=(0.0, 1.0, 0.0))
    assert int(np.argmin(level.distance)) == 59  # the stem's foot
    assert level.distance[119] == pytest.approx(0.12 + 0.12, abs=0.005)
    above = follow_branches(points, pairs, 0.004, 5, 0.01)  # a camera above: the deepest
    assert int(np.argmin(above.distance)) == 119


@pytest.mark.parametrize("down", [(0.0, 0.0, 0.0), (0.0, float("nan"), 1.0), (1.0, 0.0)])
def test_a_bad_gravity_direction_is_named(down):
    with pytest.raises(ValueError, match="plant_down"):
        DetectorConfig(plant_down=down)
