"""The Intel RealSense D435i depth error model, applied to ideal rendered depth.

Axial noise follows Intel's RMS formula sigma_z = z^2 * s / (fx * B); lateral noise jitters where
each pixel samples the scene; depth edges lose returns (holes) or get mixed depths (flying
pixels); surfaces closer than the minimum depth flicker at false far depths; beyond the maximum
range there is no return. Every random draw comes from the generator passed in.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class D435iNoise:
    """Parameters of the D435i depth error model.

    Attributes:
        subpixel: stereo matching subpixel error s [px]; Intel quotes 0.05-0.1, 0.08 typical.
        baseline: stereo baseline B [m].
        lateral_std: standard deviation of the lateral sampling jitter [px].
        edge_threshold: relative depth jump between neighbours that marks a depth edge [-].
        hole_probability: chance that an edge pixel on the far side returns no depth [-].
        flying_probability: chance that an edge pixel returns a mix of both depths [-].
        min_depth: minimum depth [m]; None derives it as fx * B / 126 (D435i disparity range).
        false_depth_range: range of the flickering false depths seen below min_depth [m].
        max_range: depths beyond this return nothing [m].
        enabled: False returns the ideal depth (for ground-truth comparisons).
    """

    subpixel: float = 0.08
    baseline: float = 0.050
    lateral_std: float = 0.3
    edge_threshold: float = 0.04
    hole_probability: float = 0.5
    flying_probability: float = 0.3
    min_depth: float | None = None
    false_depth_range: tuple[float, float] = (1.0, 10.0)
    max_range: float = 6.0
    enabled: bool = True

    def __post_init__(self) -> None:
        for name in ("subpixel", "baseline", "lateral_std", "edge_threshold", "max_range"):
            if not np.isfinite(getattr(self, name)) or getattr(self, name) < 0:
                raise ValueError(f"D435iNoise.{name} must be a finite value >= 0")
        for name in ("hole_probability", "flying_probability"):
            if not 0.0 <= getattr(self, name) <= 1.0:
                raise ValueError(f"D435iNoise.{name} must lie in [0, 1]")
        low, high = self.false_depth_range
        if not 0 < low <= high:
            raise ValueError("D435iNoise.false_depth_range must satisfy 0 < low <= high")

    def axial_std(self, depth: np.ndarray, fx: float) -> np.ndarray:
        """Returns the axial RMS error sigma_z [m] for depths [m] at focal length fx [px]."""
        return depth**2 * self.subpixel / (fx * self.baseline)

    def resolved_min_depth(self, fx: float) -> float:
        """Returns the minimum depth [m]: the configured one or fx * B / 126."""
        return self.min_depth if self.min_depth is not None else fx * self.baseline / 126.0


def apply_depth_noise(
    depth: np.ndarray, K: np.ndarray, noise: D435iNoise, rng: np.random.Generator
) -> np.ndarray:
    """Returns a noisy copy of an ideal depth image.

    Args:
        depth: (H, W) ideal depth along the optical axis [m]; 0 where nothing was hit.
        K: (3, 3) intrinsics [px].
        noise: the error model.
        rng: the generator for every random draw.

    Returns:
        (H, W) float32 depth [m], 0 where the camera returns nothing.
    """
    if not noise.enabled:
        return depth.astype(np.float32, copy=True)
    fx = float(K[0, 0])
    out = _lateral_jitter(depth, noise.lateral_std, rng)
    out = _edge_artifacts(out, noise, rng)
    valid = out > 0
    out[valid] += rng.standard_normal(int(valid.sum())) * noise.axial_std(out[valid], fx)
    out[out > noise.max_range] = 0.0
    # Below the minimum depth the stereo match fails and the camera flickers at false far depths.
    too_close = valid & (out > 0) & (out < noise.resolved_min_depth(fx))
    low, high = noise.false_depth_range
    out[too_close] = rng.uniform(low, high, int(too_close.sum()))
    return out.astype(np.float32, copy=False)


def _lateral_jitter(depth: np.ndarray, std_px: float, rng: np.random.Generator) -> np.ndarray:
    """Samples each pixel from a neighbour displaced by rounded Gaussian jitter [px]."""
    if std_px <= 0:
        return depth.astype(np.float64, copy=True)
    h, w = depth.shape
    rows = np.arange(h)[:, None] + np.rint(rng.normal(0.0, std_px, (h, w))).astype(int)
    cols = np.arange(w)[None, :] + np.rint(rng.normal(0.0, std_px, (h, w))).astype(int)
    return depth[np.clip(rows, 0, h - 1), np.clip(cols, 0, w - 1)].astype(np.float64)


def _edge_artifacts(depth: np.ndarray, noise: D435iNoise, rng: np.random.Generator) -> np.ndarray:
    """Turns far-side edge pixels into holes or flying pixels."""
    near, far = _neighbour_extremes(depth)
    jump = (far - near) > noise.edge_threshold * np.maximum(near, 1e-6)
    far_side = jump & (depth >= far - 1e-9) & (near > 0)
    draw = rng.random(depth.shape)
    holes = far_side & (draw < noise.hole_probability)
    flying = far_side & ~holes & (draw < noise.hole_probability + noise.flying_probability)
    out = depth.copy()
    out[holes] = 0.0
    mix = rng.random(int(flying.sum()))
    out[flying] = mix * near[flying] + (1.0 - mix) * far[flying]
    return out


def _neighbour_extremes(depth: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Returns the nearest valid and the farthest depth over each pixel's 4-neighbourhood [m]."""
    padded = np.pad(depth, 1, mode="edge")
    shifts = [padded[1:-1, 1:-1], padded[:-2, 1:-1], padded[2:, 1:-1], padded[1:-1, :-2],
              padded[1:-1, 2:]]
    stack = np.stack(shifts)
    far = stack.max(axis=0)
    near = np.where(stack > 0, stack, np.inf).min(axis=0)
    near[~np.isfinite(near)] = 0.0
    return near, far
