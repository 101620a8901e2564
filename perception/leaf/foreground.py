"""What both leaf detectors keep as foreground: a band of distances and the colours of leaves.

`DepthCut` and `ColorFilter` are the one home of these thresholds; `DetectorConfig` (point
clouds) and `ClassicalConfig` (RGB-D images) each hold one of both, and both detectors classify
colours with `color_classes`. The scene-following filter sets the lower hue limit of healthy
leaves per frame: sunlit leaves are yellower (real lettuce 50-65°) and shaded ones bluer than
the twin's (79-108°), while a yellow leaf stays far yellower than the leaves around it.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import cv2
import numpy as np

CUT_AXES = ("z", "range")
COLOR_METHODS = ("hsv", "scene")
MIN_SCENE_COLORS = 50  # fewer leaf-hued colours than this: no scene to follow


def check_choice(owner: str, name: str, value: str, choices: tuple[str, ...]) -> None:
    """Raises ValueError naming the valid choices when `value` is not one of them."""
    if value not in choices:
        raise ValueError(f"{owner}.{name} must be one of {', '.join(choices)}; got {value!r}")


def check_positive(owner: str, obj: object, names: tuple[str, ...], allow_zero: bool) -> None:
    """Raises ValueError for any attribute in `names` that is not finite and > 0 (or >= 0)."""
    for name in names:
        value = getattr(obj, name)
        ok = math.isfinite(value) and (value >= 0 if allow_zero else value > 0)
        if not ok:
            bound = ">= 0" if allow_zero else "> 0"
            raise ValueError(f"{owner}.{name} must be finite and {bound}; got {value!r}")


def check_range(owner: str, name: str, pair: tuple[float, float], low: float = 0.0) -> None:
    """Raises ValueError unless `pair` is (lo, hi) with low <= lo <= hi, both finite."""
    lo, hi = pair
    if not (math.isfinite(lo) and math.isfinite(hi) and low <= lo <= hi):
        raise ValueError(f"{owner}.{name} must be (lo, hi) with {low} <= lo <= hi; got {pair!r}")


@dataclass(frozen=True)
class DepthCut:
    """The background cut: only points between two distances from the camera are kept.

    Attributes:
        min_distance: nearer points are dropped [m] (below the D435i's minimum depth).
        max_distance: farther points are background [m] (the paper's cut: 0.75).
        axis: "z" measures the depth along the optical axis, "range" the distance to the
            camera centre. Depth images hold z, so the classical detector needs "z".
    """

    min_distance: float = 0.10
    max_distance: float = 0.75
    axis: str = "z"

    def __post_init__(self) -> None:
        check_choice("DepthCut", "axis", self.axis, CUT_AXES)
        check_positive("DepthCut", self, ("max_distance",), allow_zero=False)
        check_positive("DepthCut", self, ("min_distance",), allow_zero=True)
        if self.min_distance >= self.max_distance:
            raise ValueError("DepthCut.min_distance must be below max_distance; got "
                             f"{self.min_distance} >= {self.max_distance}")


@dataclass(frozen=True)
class ColorFilter:
    """Which colours are healthy leaf tissue and which discoloured (yellow, brown) leaf tissue.

    Attributes:
        method: "hsv": fixed windows of hue, saturation and value (the dissertation's filter);
            "scene": the lower hue limit of healthy leaves follows each frame, `scene_margin`
            below the median hue of its leaf-hued colours (hues from `scene_floor` to
            `green_hue[1]`), never above `green_hue[0]` nor below `scene_floor`.
        green_hue: hue range of healthy green leaves [deg, 0-360].
        min_saturation: saturation a leaf colour needs [0-1].
        min_value: brightness a leaf colour needs [0-1]. Leaves in the shade of others are
            dark but still vivid green: on the twin's indoor views (seed 1, 40 frames) 148 of
            the 213 missed leaves had their median value at 0.08-0.12 with saturation
            0.6-0.8, under the former 0.12; at 0.07 and 0.05 the same leaves pass, 0.06 keeps a
            margin above the sensor's darkest colours (RGB 15 of 255).
        discoloured_hue: hue range of yellow and brown leaf tissue [deg, 0-360] (hues in the
            healthy range excepted), or None where discoloured tissue is not told apart.
        red_hue: (from, to) hues of healthy red-leaved crops [deg], wrapping through 0 (e.g.
            (320, 35)), or None for green crops only.
        red_min_saturation: saturation a red leaf needs [0-1] (reddish soil is duller); it
            holds on its own, below `min_saturation` as well as above it.
        scene_margin: healthy hues reach this far below the frame's median leaf hue [deg].
        scene_floor: the lowest healthy green hue in any scene [deg].
    """

    method: str = "scene"
    green_hue: tuple[float, float] = (68.0, 170.0)
    min_saturation: float = 0.25
    min_value: float = 0.06
    discoloured_hue: tuple[float, float] | None = (10.0, 68.0)
    red_hue: tuple[float, float] | None = None
    red_min_saturation: float = 0.4
    scene_margin: float = 25.0
    scene_floor: float = 35.0

    def __post_init__(self) -> None:
        owner = "ColorFilter"
        check_choice(owner, "method", self.method, COLOR_METHODS)
        check_positive(owner, self, ("min_saturation", "min_value", "red_min_saturation",
                                     "scene_margin", "scene_floor"), allow_zero=True)
        for name in ("green_hue", "discoloured_hue"):
            if getattr(self, name) is not None:
                check_range(owner, name, getattr(self, name))
                if getattr(self, name)[1] > 360.0:
                    raise ValueError(f"ColorFilter.{name} must lie within 0-360 deg")
        if self.red_hue is not None and not all(0 <= h <= 360 for h in self.red_hue):
            raise ValueError(f"ColorFilter.red_hue must be (from, to) in 0-360 deg; got "
                             f"{self.red_hue!r}")
        if self.scene_floor > self.green_hue[0]:
            raise ValueError("ColorFilter.scene_floor must be at most green_hue[0]")


SCENE_COLOR = ColorFilter()
HSV_COLOR = ColorFilter(method="hsv")
# Green and red lettuce in one bed: red leaves are healthy, so no hue is called discoloured.
# Red lettuce is dull: on the Viewer cloud out2.ply (../shared/data/lettuce-realsense-ply, a frame
# no benchmark scores) 48 % of the red-hued points within 0.75 m lie below saturation 0.40 (median
# 0.41, 22 % at 0.25-0.40), so the general red floor (0.4, for reddish soil) cut red blades into
# specks. Both lettuce
# sets are hydroponic benches (no soil, their PROVENANCE.md), so red leaves need the saturation
# green ones need; soil left in the cut lies on one smooth surface larger than any blade, which
# the lettuce prior drops (`crops.py`).
LETTUCE_COLOR = ColorFilter(red_hue=(320.0, 35.0), red_min_saturation=0.25, discoloured_hue=None)


def hsv(colors: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Hue [deg, 0-360), saturation and value [0-1] of (..., 3) uint8 RGB colours."""
    flat = np.ascontiguousarray(colors, dtype=np.uint8).reshape(-1, 1, 3)
    out = cv2.cvtColor(flat, cv2.COLOR_RGB2HSV_FULL)[:, 0].astype(np.float32)
    shape = colors.shape[:-1]
    hue = (out[:, 0] * (360.0 / 256.0)).reshape(shape)
    return hue, (out[:, 1] / 255.0).reshape(shape), (out[:, 2] / 255.0).reshape(shape)


@dataclass(frozen=True)
class ColorClasses:
    """Colours split by a `ColorFilter`.

    Attributes:
        green: (...) bool healthy leaf colours (red ones included where the filter has them).
        discoloured: (...) bool yellow and brown leaf colours.
        green_floor: the lower hue limit of healthy green leaves used [deg].
    """

    green: np.ndarray
    discoloured: np.ndarray
    green_floor: float


def green_floor(hue: np.ndarray, vivid: np.ndarray, color: ColorFilter) -> float:
    """The lower hue limit of healthy green leaves for these colours [deg] (see ColorFilter)."""
    if color.method == "hsv":
        return color.green_hue[0]
    leafy = vivid & (hue >= color.scene_floor) & (hue <= color.green_hue[1])
    if int(leafy.sum()) < MIN_SCENE_COLORS:
        return color.green_hue[0]
    median = float(np.median(hue[leafy]))
    return float(np.clip(median - color.scene_margin, color.scene_floor, color.green_hue[0]))


def classify_colors(colors: np.ndarray, color: ColorFilter) -> ColorClasses:
    """Splits colours into healthy leaf and discoloured leaf.

    Args:
        colors: (..., 3) uint8 RGB (a list of point colours or an image).
        color: the filter.

    Returns:
        The classes; colours in neither (grey, dark, soil, bark outside the discoloured
        hues) are neither.
    """
    shape = colors.shape[:-1]
    if colors.size == 0:
        return ColorClasses(np.zeros(shape, bool), np.zeros(shape, bool), color.green_hue[0])
    hue, sat, val = hsv(colors)
    vivid = (sat >= color.min_saturation) & (val >= color.min_value)
    floor = green_floor(hue, vivid, color)
    green = vivid & (hue >= floor) & (hue <= color.green_hue[1])
    if color.red_hue is not None:
        start, end = color.red_hue
        reddish = (hue >= start) | (hue <= end) if start > end else (hue >= start) & (hue <= end)
        # Red tissue has its own saturation floor, below or above the green one.
        green |= reddish & (sat >= color.red_min_saturation) & (val >= color.min_value)
    discoloured = np.zeros(shape, bool)
    if color.discoloured_hue is not None:
        low, high = color.discoloured_hue
        discoloured = vivid & (hue >= low) & (hue <= high) & ~green
    return ColorClasses(green, discoloured, floor)


def color_classes(colors: np.ndarray, color: ColorFilter) -> tuple[np.ndarray, np.ndarray]:
    """(...) bool healthy and (...) bool discoloured colours (see `classify_colors`)."""
    classes = classify_colors(colors, color)
    return classes.green, classes.discoloured
