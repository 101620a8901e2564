"""The point-cloud detector end to end on hand-made clouds: accuracy, colour, whorls, order."""

import leaf_clouds as lc
import numpy as np
import pytest

from perception.leaf import DepthCut, DetectorConfig, detect_leaves, detect_leaves_traced
from perception.leaf.paper.published import detect_leaves_published


def _matches(scene, frame, detections):
    out = {}
    for det in detections:
        leaf, share = lc.leaf_of(frame, det.points)
        if leaf >= 0 and share > 0.8:
            out.setdefault(leaf, det)
    return out


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_separate_leaves_are_found_and_posed(seed):
    scene, frame = lc.scattered_frame(seed)
    found = _matches(scene, frame, detect_leaves(frame.points, frame.colors))
    healthy = [i for i, leaf in enumerate(scene.leaves) if not leaf.discoloured]
    assert set(healthy) <= set(found)
    for i in healthy:
        leaf, det = scene.leaves[i], found[i]
        assert np.abs(det.position - leaf.center).max() < 0.005
        assert det.rotation[:, 0] @ leaf.rotation[:, 0] > np.cos(np.deg2rad(5))
        assert abs(det.rotation[:, 2] @ leaf.rotation[:, 2]) > np.cos(np.deg2rad(5))


def test_discoloured_leaves_never_pass():
    for seed in range(3):
        scene, frame = lc.scattered_frame(seed, discoloured=2)
        found = _matches(scene, frame, detect_leaves(frame.points, frame.colors))
        assert not any(scene.leaves[i].discoloured for i in found)


def test_without_the_colour_filter_discoloured_leaves_are_found():
    scene, frame = lc.scattered_frame(0, discoloured=2)
    found = _matches(scene, frame, detect_leaves(frame.points, frame.colors,
                                                 DetectorConfig(use_color=False)))
    assert any(scene.leaves[i].discoloured for i in found)


def _whorl_rate(config):
    hit = total = 0
    for seed, n_leaves in WHORLS:
        scene, frame = lc.whorl_frame(seed, n_leaves)
        visible = lc.visible_fraction(scene, frame)
        found = _matches(scene, frame, detect_leaves(frame.points, frame.colors, config))
        seen = [i for i in range(n_leaves) if visible[i] >= 0.6]
        hit, total = hit + len(set(seen) & set(found)), total + len(seen)
    return hit / total


WHORLS = [(10, 4), (11, 5), (12, 6), (13, 3), (14, 4), (15, 5)]


def test_touching_whorl_leaves_are_split():
    """Whorls of 3-6 touching leaves: DBSCAN merges them; the splitter gets most back."""
    split = _whorl_rate(DetectorConfig())
    merged = _whorl_rate(DetectorConfig(split_whorls=False))
    assert split >= 0.85
    assert merged < split - 0.2
    scene, frame = lc.whorl_frame(*WHORLS[0])
    assert any(d.split for d in detect_leaves(frame.points, frame.colors))


def test_background_beyond_the_cut_is_ignored():
    scene, frame = lc.scattered_frame(0)
    far = frame.points + [0.0, 0.0, 0.6]  # every leaf now beyond 0.75 m
    assert detect_leaves(far, frame.colors) == []
    assert detect_leaves(far, frame.colors, DetectorConfig(cut=DepthCut(max_distance=1.2)))


def test_trace_records_every_stage_in_order():
    _, frame = lc.scattered_frame(0)
    trace = detect_leaves_traced(frame.points, frame.colors)
    assert list(trace.seconds) == ["cut", "voxel", "color", "neighbours", "outliers", "dbscan",
                                   "fit", "rejoin", "petiole", "partial", "sort"]
    assert trace.counts["petiole"] <= trace.counts["fit"]  # blades whose petiole was found
    assert trace.counts["cut"] < len(frame.points)  # the wall is cut first
    assert trace.counts["voxel"] < trace.counts["cut"]
    assert all(v >= 0 for v in trace.seconds.values())


def test_no_voxels_still_detects():
    scene, frame = lc.scattered_frame(1, n_leaves=3, discoloured=0)
    config = DetectorConfig(voxel_size=0.0, eps=0.003, outlier_radius=0.003, min_points=10,
                            split_radius=0.003, min_cluster_points=200)
    found = _matches(scene, frame, detect_leaves(frame.points, frame.colors, config))
    assert len(found) == 3


def test_published_order_baseline_finds_separate_leaves_but_no_stem_side():
    scene, frame = lc.scattered_frame(0)
    found = _matches(scene, frame, detect_leaves_published(frame.points, frame.colors))
    healthy = [i for i, leaf in enumerate(scene.leaves) if not leaf.discoloured]
    assert len(set(healthy) & set(found)) >= len(healthy) - 1
    for det in found.values():
        assert np.linalg.det(det.rotation) == pytest.approx(1.0)
    seconds = {}
    detect_leaves_published(frame.points, frame.colors, seconds=seconds)
    assert list(seconds)[:2] == ["outliers", "cut"]  # the published order
    assert detect_leaves_published(np.zeros((0, 3))) == []
