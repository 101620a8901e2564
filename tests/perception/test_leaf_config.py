"""Detector configs: defaults with units, validation that names the valid choices, presets."""

import math

import pytest

from perception.leaf import ClassicalConfig, DetectorConfig
from perception.leaf.config import DISTANCE_PRESETS


def test_defaults_follow_the_seed():
    config = DetectorConfig()
    assert config.max_distance == 0.75  # the seed's background cut [m]
    assert config.outlier_radius <= config.eps  # one neighbour search serves both


@pytest.mark.parametrize("field, value, words", [
    ("cut_axis", "x", "z, range"),
    ("outlier_method", "median", "radius, statistical, none"),
    ("normal_sign", "up", "camera, fold"),
])
def test_bad_choices_list_the_valid_ones(field, value, words):
    with pytest.raises(ValueError, match=words):
        DetectorConfig(**{field: value})


@pytest.mark.parametrize("changes", [
    {"eps": 0.0}, {"eps": math.nan}, {"max_distance": -1.0}, {"voxel_size": -0.001},
    {"min_points": 0}, {"min_distance": 1.0}, {"outlier_radius": 0.01, "eps": 0.005},
    {"length": (0.2, 0.1)}, {"green_hue": (math.inf, 200.0)}, {"split_levels": 0},
])
def test_invalid_values_raise(changes):
    with pytest.raises(ValueError, match="DetectorConfig"):
        DetectorConfig(**changes)


def test_with_validates_and_names_unknown_fields():
    assert DetectorConfig().with_(eps=0.008, outlier_radius=0.008).eps == 0.008
    with pytest.raises(ValueError, match="valid"):
        DetectorConfig().with_(epsilon=0.01)
    with pytest.raises(ValueError):
        DetectorConfig().with_(eps=-1.0)


def test_presets_cut_farther_with_larger_eps_and_fewer_min_points_as_the_seed_found():
    near, mid, far = (DetectorConfig.for_distance(d) for d in (0.25, 0.8, 1.4))
    assert near == DetectorConfig()
    assert near.max_distance < mid.max_distance < far.max_distance
    assert near.eps <= mid.eps <= far.eps
    assert near.min_points >= mid.min_points >= far.min_points
    assert DetectorConfig.for_distance(50.0) == far
    assert len(DISTANCE_PRESETS) == 3
    with pytest.raises(ValueError, match="distance"):
        DetectorConfig.for_distance(0.0)


def test_classical_config_validation():
    assert ClassicalConfig().max_depth == 0.75
    with pytest.raises(ValueError, match="ClassicalConfig.dilate"):
        ClassicalConfig(dilate=0)
    with pytest.raises(ValueError, match="angle"):
        ClassicalConfig(angle=(-100.0, 0.0))
    with pytest.raises(ValueError, match="min_depth"):
        ClassicalConfig(min_depth=1.0, max_depth=0.5)
