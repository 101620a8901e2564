"""Configuration of the point-cloud leaf detector: every stage's parameters with their units.

Defaults suit the wrist D435i at 0.2-0.5 m from the canopy (848 × 480 depth); `for_distance`
returns the presets of the eps/MinPoints search for farther bands.
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass, fields, replace

from perception.files import json_plain
from perception.leaf.crops import LeafPrior
from perception.leaf.foreground import (
    ColorFilter,
    DepthCut,
    check_choice,
    check_positive,
    check_range,
)

OUTLIER_METHODS = ("radius", "statistical", "none")
NORMAL_SIGNS = ("camera", "fold")
SPLITTERS = ("whorl", "strap")


@dataclass(frozen=True)
class DetectorConfig:
    """Parameters of `detect_leaves`, stage by stage.

    Attributes:
        cut: the background cut (distances from the camera that are kept).
        voxel_size: voxel edge of the optional downsampling [m]; 0 keeps every point.
        outlier_method: "radius" drops points with fewer than `outlier_min_neighbors` within
            `outlier_radius` (from the same neighbour search as DBSCAN), "statistical" drops
            points whose mean distance to `outlier_k` neighbours exceeds the mean by
            `outlier_std_ratio` standard deviations (a second search), "none" keeps all.
        outlier_radius: radius of the radius outlier test [m]; at most `eps`.
        outlier_min_neighbors: neighbours needed within `outlier_radius` to stay [-].
        outlier_k: neighbours of the statistical test [-].
        outlier_std_ratio: threshold of the statistical test [std].
        use_color: apply the colour filter when colours are given.
        color: healthy and discoloured leaf colours.
        max_discoloured_share: a cluster whose box holds more discoloured points than this share
            of its own points is a discoloured leaf and is dropped [-].
        eps: DBSCAN neighbour radius [m].
        min_points: DBSCAN MinPoints, neighbours (self included) that make a core point [-].
        min_cluster_points: fewest points a leaf may have [-].
        leaf: the crop's leaf-size and shape priors (`perception.leaf.crops`).
        split_whorls: split clusters that fail the leaf filters.
        splitter: "whorl" splits merged clusters by normal-aware region growing (blades
            meeting at an angle); "strap" follows each branch of a plant from its base
            (strap leaves leaving a stalk or stem), see `perception.leaf.split.straps`.
        split_residual: a cluster that passes the leaf filters is only split when its points
            lie farther than this (RMS) from one quadratic surface [m]; scaled by
            (z / split_noise_depth)² beyond `split_noise_depth`, as the sensor noise.
        split_noise_depth: depth beyond which the sensor noise, not the blade's shape, sets the
            residual of a single leaf [m] (on the twin, 95 % of single leaves stay within the
            allowance at every depth).
        split_radius: neighbour radius of the splitter's normals [m]; at most `eps` reuses the
            DBSCAN graph, a larger one searches each cluster again.
        split_angle: largest normal change between neighbours inside one leaf [deg].
        split_variation: points whose surface variation λ0 / Σλ exceeds this many times the
            cluster's median (a crease, a contact) do not join regions [-].
        split_levels: levels of region growing; each divides `split_variation` by 1.5 [-].
        split_residual_gain: parts are separate blades, not one, when their union's RMS
            distance from its one surface exceeds their own pooled RMS this many times (and
            the union is off one surface by `split_residual`) [-].
        split_normal_gap: a cluster region growing cannot cut is split in two by its point
            normals when their two populations lie farther apart than this (overlapping
            blades meeting at an angle, joined by a smooth band of blended normals) [deg].
        thickness_noise: allowance for sensor noise on top of the prior's `max_thickness`
            [m]; the far distance presets widen it.
        max_points: most points after the cut that the neighbour search may take [-]; a
            denser cloud is downsampled with larger voxels until it fits (reported in the
            trace as capped).
        split_budget: most cluster points the splitter may take per frame [-]; merged
            clusters are split nearest first, the rest are judged whole (reported as capped).
        max_split_points: clusters larger than this are never split [-]: no whorl is that
            large, a floor or a wall is.
        split_points: most merged points the splitter works on at full resolution per frame
            [-]; more are split on voxels coarse enough to bring them under it, and each part
            is refitted on its own points.
        max_split_rounds: rounds of batched fits and region growing the splitter may run
            per frame [-]; splits still running then end with their cluster judged whole.
        max_split_work: points the splitter's requests may ask about per frame, summed over
            its rounds [-] (the twin's frames ask for 4-26 k); beyond it, as for rounds.
        max_halvings: halvings by the normal populations per frame [-] (the twin's frames
            need under 10, without colour under 60); further regions stay as they are.
        petiole_width: a run of the blade narrower than this at one end is a petiole [m].
        petiole_length: shortest such run taken for a petiole; a pointed tip is narrow for
            less [m].
        petioles: look for each blade's petiole among the leaf-coloured points (near views of
            leaves with petioles; `blades/petiole.py`).
        cut_margin: the planner's cut past the blade base along the petiole, where a
            detection's `stem_point` lies [m].
        rejoin: join the fragments of a leaf that a nearer one crosses into one blade
            (`blades/fragments.py`).
        partial: judge whether each blade is a fragment of a partly hidden leaf
            (`blades/partial.py`).
        normal_sign: "camera" turns the normal toward the camera; "fold" picks the side the blade
            halves fold up to (the leaf's upper side), falling back to "camera" when unsure.
        plant_down: direction of gravity in the camera frame [-], where the strap splitter
            finds a plant's base (its point farthest along it): (0, 0, 1), the deepest point,
            for a camera looking down on the plant; (0, 1, 0), the lowest, for a level camera
            beside it.
    """

    cut: DepthCut = DepthCut()
    voxel_size: float = 0.003
    outlier_method: str = "radius"
    outlier_radius: float = 0.006
    outlier_min_neighbors: int = 4
    outlier_k: int = 20
    outlier_std_ratio: float = 2.0
    use_color: bool = True
    color: ColorFilter = ColorFilter()
    max_discoloured_share: float = 0.25
    eps: float = 0.006
    min_points: int = 6
    min_cluster_points: int = 40
    leaf: LeafPrior = LeafPrior()
    split_whorls: bool = True
    splitter: str = "whorl"
    split_residual: float = 0.0011
    split_noise_depth: float = 0.45
    split_residual_gain: float = 1.5
    split_radius: float = 0.006
    split_angle: float = 12.0
    split_variation: float = 3.0
    split_levels: int = 2
    split_normal_gap: float = 15.0
    thickness_noise: float = 0.0
    max_points: int = 120_000
    split_budget: int = 60_000
    max_split_points: int = 25_000
    split_points: int = 10_000
    max_split_rounds: int = 40
    max_split_work: int = 60_000
    max_halvings: int = 40
    petiole_width: float = 0.007
    petiole_length: float = 0.012
    petioles: bool = True
    cut_margin: float = 0.010
    rejoin: bool = True
    partial: bool = True
    normal_sign: str = "fold"
    plant_down: tuple[float, float, float] = (0.0, 0.0, 1.0)

    def __post_init__(self) -> None:
        owner = "DetectorConfig"
        _check_types(owner, self, {"cut": DepthCut, "color": ColorFilter, "leaf": LeafPrior})
        check_choice(owner, "outlier_method", self.outlier_method, OUTLIER_METHODS)
        check_choice(owner, "splitter", self.splitter, SPLITTERS)
        check_choice(owner, "normal_sign", self.normal_sign, NORMAL_SIGNS)
        check_positive(owner, self, (
            "outlier_radius", "eps", "outlier_std_ratio",
            "split_residual", "split_noise_depth", "split_residual_gain", "split_radius",
            "split_angle", "split_normal_gap", "split_variation", "petiole_width",
            "petiole_length",
        ), allow_zero=False)
        check_positive(owner, self, ("voxel_size", "max_discoloured_share", "thickness_noise",
                                     "cut_margin"), allow_zero=True)
        down = self.plant_down
        if (len(down) != 3 or not all(math.isfinite(v) for v in down)
                or math.hypot(*down) == 0.0):
            raise ValueError(f"DetectorConfig.plant_down must be 3 finite numbers, not all 0; "
                             f"got {down!r}")
        if self.outlier_radius > self.eps:
            raise ValueError("DetectorConfig.outlier_radius must be <= eps (one neighbour search)")
        for name in ("outlier_min_neighbors", "outlier_k", "min_points", "min_cluster_points",
                     "split_levels", "max_points", "split_budget", "max_split_points",
                     "split_points", "max_split_rounds", "max_split_work", "max_halvings"):
            if int(getattr(self, name)) < 1:
                raise ValueError(f"DetectorConfig.{name} must be an integer >= 1")

    def with_(self, **changes: object) -> DetectorConfig:
        """Returns a copy with `changes` applied (validated); unknown names list the valid ones."""
        valid = {f.name for f in fields(self)}
        unknown = sorted(set(changes) - valid)
        if unknown:
            raise ValueError(f"unknown DetectorConfig fields {unknown}; valid: {sorted(valid)}")
        return replace(self, **changes)  # type: ignore[arg-type]

    def describe(self) -> dict[str, object]:
        """Every setting as JSON-ready values (nested configs as dicts, inf as None)."""
        out = json_plain(asdict(self))
        assert isinstance(out, dict)
        return out

    @classmethod
    def for_distance(cls, distance: float) -> DetectorConfig:
        """Preset for a camera-to-canopy distance [m], from the eps/MinPoints search per band.

        Farther bands need a farther background cut, a larger eps and fewer MinPoints, as the
        dissertation found: the cloud is sparser (pixel pitch z / fx) and noisier (σ_z ∝ z²).
        The cut lies at least `CUT_BEYOND` behind the canopy.
        """
        if not math.isfinite(distance) or distance <= 0:
            raise ValueError(f"distance must be a finite value > 0 [m]; got {distance!r}")
        changes = next((c for upper, c in DISTANCE_PRESETS if distance <= upper),
                       DISTANCE_PRESETS[-1][1])
        config = cls().with_(**changes)
        if config.cut.max_distance < distance + CUT_BEYOND:
            config = config.with_(cut=replace(config.cut, max_distance=distance + CUT_BEYOND))
        return config

    @classmethod
    def for_crop(cls, name: str, distance: float | None = None) -> DetectorConfig:
        """Preset for a crop (`perception.leaf.crops.CROPS`) at a camera distance [m].

        Args:
            name: "avocado" (today's settings, the default), "lettuce", "maize", or explicit
                typical leaf sizes "W1-W2xL1-L2" in mm (width x length).
            distance: camera-to-canopy distance [m]; None keeps the near (0.2-0.5 m) settings.
        """
        from perception.leaf.crops import crop_changes, leaf_prior

        base = cls() if distance is None else cls.for_distance(distance)
        return base.with_(**crop_changes(leaf_prior(name), base.voxel_size))


CUT_BEYOND = 0.25  # [m] the background cut lies at least this far behind the canopy
# (upper bound of the camera-to-canopy distance [m], changes from the defaults).
DISTANCE_PRESETS: tuple[tuple[float, dict[str, object]], ...] = (
    (0.5, {}),
    (1.0, {"cut": DepthCut(max_distance=1.4), "voxel_size": 0.004, "eps": 0.009,
           "outlier_radius": 0.009, "split_radius": 0.009, "min_points": 6,
           "min_cluster_points": 25, "thickness_noise": 0.015, "petioles": False}),
    (math.inf, {"cut": DepthCut(max_distance=2.1), "voxel_size": 0.0, "eps": 0.016,
                "outlier_radius": 0.016, "split_radius": 0.016, "min_points": 4,
                "min_cluster_points": 15, "thickness_noise": 0.045, "petioles": False}),
)


def farthest_cut() -> float:
    """The background cut of the farthest band of the eps/MinPoints search [m]."""
    cut = DISTANCE_PRESETS[-1][1]["cut"]
    assert isinstance(cut, DepthCut)
    return cut.max_distance


@dataclass(frozen=True)
class ClassicalConfig:
    """Parameters of the classical 2-D detector (`detect_leaves_classical`, Section 3.2.1).

    Attributes:
        cut: depth segmentation: pixels outside it are background (its axis must be "z").
        color: the colours of healthy leaves (the green tier of the mask).
        dilate: size of the dilation that smooths the mask's edges [px].
        canny: (low, high) Canny thresholds on the grey and the depth image [0-255].
        depth_edge: depth steps larger than this between neighbours are edges too [m].
        edge_width: edges are widened to this before cutting the mask along them [px].
        opening: size of the opening that removes slivers and thin bridges [px].
        min_intensity: first classification: mean brightness inside a contour [0-1].
        area: first classification: range of the leaf area the contour covers [m^2].
        ratio: second classification: range of the box's long / short side [-].
        angle: second classification: range of the box's long-axis angle from the image's
            x axis that the robot may approach [deg, -90 to 90].
        merge_distance: boxes whose centres lie closer than this share of the smaller box's
            short side are one leaf seen twice (double edges) [-].
    """

    cut: DepthCut = DepthCut()
    color: ColorFilter = ColorFilter()
    dilate: int = 3
    canny: tuple[float, float] = (40.0, 120.0)
    depth_edge: float = 0.012
    edge_width: int = 3
    opening: int = 5
    min_intensity: float = 0.12
    area: tuple[float, float] = (3e-4, 1.5e-2)
    ratio: tuple[float, float] = (1.2, 5.0)
    angle: tuple[float, float] = (-90.0, 90.0)
    merge_distance: float = 0.6

    def __post_init__(self) -> None:
        owner = "ClassicalConfig"
        _check_types(owner, self, {"cut": DepthCut, "color": ColorFilter})
        if self.cut.axis != "z":
            raise ValueError("ClassicalConfig.cut.axis must be 'z': depth images hold z")
        check_positive(owner, self, ("depth_edge", "merge_distance"), False)
        check_positive(owner, self, ("min_intensity",), True)
        for name in ("dilate", "edge_width", "opening"):
            if int(getattr(self, name)) < 1:
                raise ValueError(f"ClassicalConfig.{name} must be an integer >= 1 [px]")
        for name in ("canny", "area", "ratio"):
            check_range(owner, name, getattr(self, name))
        check_range(owner, "angle", self.angle, low=-90.0)
        if self.angle[1] > 90.0:
            raise ValueError("ClassicalConfig.angle must lie within -90 to 90 deg")


def _check_types(owner: str, obj: object, types: dict[str, type]) -> None:
    """Raises ValueError when a nested config field holds the wrong type."""
    for name, kind in types.items():
        value = getattr(obj, name)
        if not isinstance(value, kind):
            raise ValueError(f"{owner}.{name} must be a {kind.__name__}; got "
                             f"{type(value).__name__}")
