"""Reading real files right: colour under sun and shade, axes, channel order, text and images."""

import colorsys

import cv2
import leaf_clouds as lc
import numpy as np
import pytest

from perception.leaf.foreground import (
    HSV_COLOR,
    LETTUCE_COLOR,
    SCENE_COLOR,
    ColorFilter,
    classify_colors,
)
from perception.leaf.readers.conventions import bgr_suspected, choose_frame
from perception.leaf.readers.headers import CloudFileError
from perception.leaf.readers.images import check_pair, parse_intrinsics, read_pair
from perception.leaf.readers.textclouds import read_text_cloud


def _hsv(h, s, v, n=200) -> np.ndarray:
    rgb = np.array(colorsys.hsv_to_rgb(h / 360.0, s, v)) * 255
    return np.repeat(np.rint(rgb).astype(np.uint8)[None], n, axis=0)


def test_sunlit_lettuce_is_green_where_the_fixed_window_calls_it_discoloured():
    sunlit = _hsv(55.0, 0.75, 0.7)  # real lettuce in the sun: 50-65 deg
    assert not classify_colors(sunlit, HSV_COLOR).green.any()
    scene = classify_colors(sunlit, SCENE_COLOR)
    assert scene.green.all() and scene.green_floor < 55.0


def test_yellow_leaves_stay_discoloured_among_healthy_twin_leaves():
    frame = np.vstack([_hsv(93.0, 0.7, 0.35, 900), _hsv(50.0, 0.7, 0.7, 100),  # 10 % yellow
                       _hsv(25.0, 0.6, 0.35, 50)])
    classes = classify_colors(frame, SCENE_COLOR)
    assert classes.green[:900].all() and not classes.green[900:].any()
    assert classes.discoloured[900:].all()


def test_red_leaved_crops_are_a_preset():
    red = _hsv(8.0, 0.65, 0.45)
    assert not classify_colors(red, SCENE_COLOR).green.any()
    assert classify_colors(red, LETTUCE_COLOR).green.all()
    soil_floor = ColorFilter(red_hue=(320.0, 35.0))  # the general red floor, 0.4
    assert not classify_colors(_hsv(8.0, 0.3, 0.7), soil_floor).green.any()  # dull soil


def test_dull_red_lettuce_passes_the_lettuce_filter_only():
    dull = _hsv(12.0, 0.3, 0.4)  # the red heads of the Viewer clouds: saturation 0.25-0.40
    assert classify_colors(dull, LETTUCE_COLOR).green.all()
    assert not classify_colors(dull, SCENE_COLOR).green.any()
    assert not classify_colors(dull, ColorFilter(red_hue=(320.0, 35.0))).green.any()
    assert not classify_colors(_hsv(12.0, 0.15, 0.4), LETTUCE_COLOR).green.any()  # greyish


def test_a_red_floor_below_the_green_one_holds_for_red_only():
    low = ColorFilter(red_hue=(320.0, 35.0), red_min_saturation=0.15)
    assert classify_colors(_hsv(350.0, 0.18, 0.5), low).green.all()
    assert not classify_colors(_hsv(90.0, 0.18, 0.5), low).green.any()  # green keeps 0.25
    assert not classify_colors(_hsv(350.0, 0.5, 0.03), low).green.any()  # too dark


def test_frames_are_detected_from_the_header_or_the_points():
    rng = np.random.default_rng(0)
    camera = rng.uniform([-0.2, -0.2, 0.3], [0.2, 0.2, 0.6], (500, 3))
    assert choose_frame(camera).frame == "opencv"
    viewer = camera * [1, -1, -1]
    choice = choose_frame(viewer)
    assert choice.frame == "opengl" and "z < 0" in choice.reason
    np.testing.assert_allclose(choice.apply(viewer), camera)
    named = choose_frame(camera, ("pointcloud saved from Realsense Viewer",))
    assert named.frame == "opengl" and "Realsense Viewer" in named.reason
    scan = rng.uniform([-0.1, -0.1, -0.05], [0.1, 0.1, 0.3], (500, 3))
    seen = choose_frame(scan)
    assert seen.frame == "scan" and (seen.apply(scan)[:, 2] > 0.29).all()
    assert choose_frame(camera, ("Created by Polycam",)).frame == "scan"
    with pytest.raises(ValueError, match="auto, opencv, opengl, scan"):
        choose_frame(camera, frame="up")


def test_blue_first_colours_are_suspected():
    plants = np.vstack([_hsv(100.0, 0.7, 0.5, 500), _hsv(5.0, 0.7, 0.6, 300)])
    assert not bgr_suspected(plants) and bgr_suspected(plants[:, ::-1])


def test_text_clouds_take_colours_when_columns_4_to_6_are_colours(tmp_path):
    path = tmp_path / "scan.txt"
    path.write_text("0.1 0.2 0.3 10 200 30 3 0\n0.2 0.2 0.3 12 190 40 3 1\n")
    points, colors, columns = read_text_cloud(path)
    np.testing.assert_allclose(points[1], [0.2, 0.2, 0.3])
    np.testing.assert_array_equal(colors[0], [10, 200, 30])
    assert "2 more ignored" in columns
    path.write_text("0.1 0.2 0.3 3\n0.2 0.2 0.3 5\n")
    assert read_text_cloud(path)[1] is None


@pytest.mark.parametrize("text, words", [
    ("0.1 0.2 0.3\n0.1 x 0.3\n", "line 2: '0.1 x 0.3' is not numbers"),
    ("0.1 0.2 0.3\n0.1 0.2\n", "line 2: has 2 columns, the first line 3"),
    ("0.1 0.2\n0.3 0.4\n", "line 1: has 2 columns"),
    ("", "is empty"),
])
def test_broken_text_clouds_name_the_line(tmp_path, text, words):
    path = tmp_path / "scan.xyz"
    path.write_text(text)
    with pytest.raises(CloudFileError, match=words):
        read_text_cloud(path)


def test_intrinsics_are_four_numbers():
    np.testing.assert_allclose(parse_intrinsics("615,615,320,240")[0], [615, 0, 320])
    for text in ("615,615,320", "a,b,c,d", "0,615,320,240", "nan,1,1,1"):
        with pytest.raises(ValueError, match="intrinsics"):
            parse_intrinsics(text)


def test_depth_and_colour_pairs_are_read_in_metres_and_rgb(tmp_path):
    _, frame = lc.scattered_frame(0)
    depth_mm = np.rint(np.nan_to_num(frame.depth, posinf=0.0) * 1000).astype(np.uint16)
    cv2.imwrite(str(tmp_path / "d.png"), depth_mm)
    cv2.imwrite(str(tmp_path / "c.png"), frame.rgb[..., ::-1])
    got = read_pair(tmp_path / "d.png", tmp_path / "c.png", frame.K, 0.001)
    np.testing.assert_allclose(got.depth, depth_mm / 1000.0, atol=1e-6)
    np.testing.assert_array_equal(got.rgb, frame.rgb)
    swapped = read_pair(tmp_path / "d.png", tmp_path / "c.png", frame.K, 0.001, bgr=True)
    np.testing.assert_array_equal(swapped.rgb, frame.rgb[..., ::-1])
    cv2.imwrite(str(tmp_path / "small.png"), frame.rgb[::2, ::2])
    with pytest.raises(CloudFileError, match="registered to the depth"):
        check_pair(tmp_path / "d.png", tmp_path / "small.png")
    with pytest.raises(CloudFileError, match="depth must be one channel"):
        check_pair(tmp_path / "c.png", None)
