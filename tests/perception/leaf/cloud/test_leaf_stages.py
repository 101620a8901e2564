"""Early stages: distance cut, voxels, HSV classes, the radius graph and outlier tests."""

import itertools

import numpy as np
import pytest
from scipy.spatial import distance_matrix

from perception.leaf import ColorFilter, DepthCut, DetectorConfig
from perception.leaf.cloud.stages import (
    ClusterEdges,
    check_cloud,
    distance_mask,
    outlier_mask,
    radius_graph,
    voxel_downsample,
)
from perception.leaf.foreground import color_classes


def test_distance_cut_drops_far_near_nan_inf_and_zero_depth():
    pts = np.array([[0, 0, 0.3], [0, 0, 0.8], [0, 0, 0.05], [np.nan, 0, 0.3], [0, np.inf, 0.3],
                     [0, 0, 0.0], [0, 0, np.nan]])
    np.testing.assert_array_equal(distance_mask(pts, DepthCut()),
                                  [True, False, False, False, False, False, False])


def test_range_cut_uses_the_distance_to_the_camera():
    pts = np.array([[0.6, 0.0, 0.6], [0.1, 0.0, 0.6]])
    np.testing.assert_array_equal(distance_mask(pts, DepthCut(axis="range")), [False, True])
    np.testing.assert_array_equal(distance_mask(pts, DepthCut()), [True, True])


def test_voxels_average_points_and_colours():
    pts = np.array([[0.0001, 0.0001, 0.3001], [0.0009, 0.0009, 0.3009], [0.01, 0.0, 0.3]])
    rgb = np.array([[0, 100, 0], [0, 200, 0], [255, 0, 0]], np.uint8)
    mean, colors = voxel_downsample(pts, rgb, 0.003)
    assert len(mean) == 2
    row = int(np.argmin(mean[:, 0]))
    np.testing.assert_allclose(mean[row], pts[:2].mean(axis=0))
    np.testing.assert_array_equal(colors[row], [0, 150, 0])
    same, none = voxel_downsample(pts, None, 0.0)
    assert same is pts and none is None


def test_hsv_classes_follow_the_twin_colours():
    rgb = np.array([[54, 87, 28], [178, 158, 50], [89, 58, 36], [120, 118, 112], [5, 8, 3]],
                   np.uint8)
    green, discoloured = color_classes(rgb, ColorFilter())
    np.testing.assert_array_equal(green, [True, False, False, False, False])
    np.testing.assert_array_equal(discoloured, [False, True, True, False, False])
    image_green, _ = color_classes(rgb.reshape(1, 5, 3), ColorFilter())
    np.testing.assert_array_equal(image_green[0], green)  # images and point lists alike


def test_shaded_leaves_stay_green_and_dark_grey_does_not():
    # The twin's leaves in the shade of others: value 0.08-0.12, saturation 0.6-0.8.
    rgb = np.array([[9, 22, 7], [12, 28, 10], [20, 21, 19], [4, 6, 2]], np.uint8)
    green, _ = color_classes(rgb, ColorFilter())
    np.testing.assert_array_equal(green, [True, True, False, False])


def test_radius_graph_matches_brute_force():
    rng = np.random.default_rng(0)
    pts = rng.uniform(0, 0.05, (300, 3))
    graph = radius_graph(pts, 0.008)
    d = distance_matrix(pts, pts)
    expected = {(i, j) for i, j in itertools.combinations(range(300), 2) if d[i, j] <= 0.008}
    assert {tuple(p) for p in graph.pairs} == expected
    np.testing.assert_allclose(graph.length, d[graph.pairs[:, 0], graph.pairs[:, 1]])
    np.testing.assert_array_equal(graph.degree(), (d <= 0.008).sum(axis=1) - 1)


def test_subgraphs_renumber_in_order():
    pts = np.array([[0, 0, 0], [0.001, 0, 0], [0.002, 0, 0], [0.1, 0, 0], [0.101, 0, 0]], float)
    graph = radius_graph(pts, 0.0015)
    sub = graph.subgraph(np.array([False, True, True, True, True]))
    assert sub.n_points == 4 and {tuple(p) for p in sub.pairs} == {(0, 1), (2, 3)}
    labels = np.array([0, 0, 0, 1, 1])
    edges = ClusterEdges(graph, labels, 2)
    assert {tuple(p) for p in edges.subgraph(1, np.array([3, 4])).pairs} == {(0, 1)}
    assert edges.subgraph(0, np.array([0, 1, 2])).n_points == 3
    only = ClusterEdges(graph, labels, 2, clusters=np.array([1]))
    assert {tuple(p) for p in only.subgraph(1, np.array([3, 4])).pairs} == {(0, 1)}
    assert len(only.subgraph(0, np.array([0, 1, 2])).pairs) == 0


@pytest.mark.parametrize("method", ["radius", "statistical"])
def test_outlier_tests_drop_isolated_points(method):
    rng = np.random.default_rng(1)
    plane = np.column_stack([rng.uniform(0, 0.05, (2000, 2)), np.full(2000, 0.3)])
    stray = np.array([[0.2, 0.2, 0.5], [0.025, 0.025, 0.35]])
    pts = np.vstack([plane, stray])
    config = DetectorConfig(outlier_method=method)
    keep = outlier_mask(pts, radius_graph(pts, config.eps), config)
    assert not keep[-2:].any() and keep[:-2].mean() > 0.97
    assert outlier_mask(pts, radius_graph(pts, config.eps),
                        DetectorConfig(outlier_method="none")).all()


def test_check_cloud_casts_and_keeps_shape():
    pts, rgb = check_cloud(np.zeros((4, 3), np.float32), np.zeros((4, 3), np.int64))
    assert pts.dtype == np.float64 and rgb.dtype == np.uint8


def test_inner_pairs_are_the_edges_among_the_asked_points():
    rng = np.random.default_rng(2)
    pts = rng.uniform(0, 0.05, (200, 3))
    graph = radius_graph(pts, 0.01)
    index = np.sort(rng.choice(200, 80, replace=False))
    expected = {(int(a), int(b)) for a, b in graph.pairs
                if a in set(index) and b in set(index)}
    got = {(int(index[a]), int(index[b])) for a, b in graph.inner_pairs(index)}
    assert got == {tuple(sorted(p)) for p in expected}
