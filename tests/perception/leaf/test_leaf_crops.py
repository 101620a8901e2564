"""Crop presets: one named home of the leaf priors, explicit ranges, and what oversize means."""

import leaf_clouds as lc
import numpy as np
import pytest

from perception.leaf import DetectorConfig, detect_leaves
from perception.leaf.crops import CROPS, LeafPrior, explicit_prior, leaf_prior


def test_avocado_is_the_default_and_today_s_settings():
    assert DetectorConfig.for_crop("avocado") == DetectorConfig()
    assert DetectorConfig.for_crop("avocado", 0.8) == DetectorConfig.for_distance(0.8)
    assert DetectorConfig().leaf.length == (0.03, 0.20) and DetectorConfig().leaf.width[0] == 0.012


def test_lettuce_takes_red_leaves_and_maize_follows_straps():
    lettuce, maize = DetectorConfig.for_crop("lettuce"), DetectorConfig.for_crop("maize")
    assert lettuce.color.red_hue is not None and lettuce.color.discoloured_hue is None
    assert maize.splitter == "strap" and maize.leaf.ratio[1] > 20
    assert DetectorConfig.for_crop("lettuce", 2.1).cut.max_distance > 2.1


def test_explicit_ranges_follow_the_avocado_margins():
    prior = explicit_prior("24-86x54-150")  # the dissertation's avocado leaves
    assert prior.width == pytest.approx((0.0132, 0.1118))
    assert prior.length == pytest.approx((0.0297, 0.195))
    small = DetectorConfig.for_crop("3-6x9-17")  # tomato cotyledons: finer voxels
    assert small.voxel_size == pytest.approx(0.003 / 8) and small.eps == 2 * small.voxel_size


@pytest.mark.parametrize("name, words", [("banana", "avocado, lettuce, maize"),
                                         ("24-86", "W1-W2xL1-L2"), ("86-24x54-150", "W1 <= W2")])
def test_bad_crop_names_list_what_is_valid(name, words):
    with pytest.raises(ValueError, match=words):
        leaf_prior(name)


def _long_blade(length: float) -> lc.Scene:
    """One flat blade `length` long, face-on at 0.35 m, with no petiole."""
    T = lc.frame_from(np.array([0.0, 0.0, 0.35]), np.array([1.0, 0.2, 0.0]),
                      np.array([0.0, 0.0, -1.0]))
    return lc.Scene(leaves=[lc.Leaf(T, length=length, width=0.06, droop=0.0, fold=0.0,
                                    petiole=0.0)], wall=None)


@pytest.mark.parametrize("oversize, count, flagged", [("keep", 1, False), ("flag", 1, True),
                                                      ("drop", 0, False)])
def test_a_long_blade_on_one_surface_is_never_cut_for_its_length(oversize, count, flagged):
    frame = lc.render(_long_blade(0.30), seed=0)
    prior = LeafPrior(length=(0.03, 0.20), oversize=oversize)
    found = detect_leaves(frame.points, frame.colors, DetectorConfig(leaf=prior))
    assert len(found) == count
    if count:
        assert found[0].dimensions[0] > 0.25 and bool(found[0].flags) == flagged


# RGB of HSV (10 deg, 0.30, 0.40): the dull red of the red heads in the Viewer clouds.
DULL_RED = (102, 77, 71)


def test_a_dull_red_blade_is_a_lettuce_leaf_and_no_avocado_leaf():
    T = lc.frame_from(np.array([0.0, 0.0, 0.4]), np.array([1.0, 0.3, 0.0]),
                      np.array([0.0, 0.0, -1.0]))
    blade = lc.Leaf(T, length=0.10, width=0.07, droop=2.0, fold=4.0, petiole=0.0,
                    color=DULL_RED)
    frame = lc.render(lc.Scene(leaves=[blade]), seed=0)
    lettuce = detect_leaves(frame.points, frame.colors, DetectorConfig.for_crop("lettuce"))
    assert len(lettuce) == 1
    assert lettuce[0].dimensions[0] == pytest.approx(0.10, abs=0.015)
    assert np.linalg.norm(lettuce[0].position - blade.center) < 0.01
    assert detect_leaves(frame.points, frame.colors, DetectorConfig()) == []


def test_presets_are_named_and_documented():
    assert set(CROPS) == {"avocado", "lettuce", "maize"}
    assert all(prior.name == name for name, prior in CROPS.items())
