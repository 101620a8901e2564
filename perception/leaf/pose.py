"""6D pose, size, stem and tip of one leaf from its points, fitted to the blade surface.

The blade frame starts from the principal axes of the points; the midrib is then the line
through the middles of the blade's cross-sections (the blade is symmetric about it), a quadratic
surface h(u, v) takes up droop and fold, and the centre, stem and tip are read off that surface,
not off a bounding box. Stem and tip are told apart by a petiole stalk at one end, by the side
toward a whorl's hub, and by the width profile: the blade is widest nearer its base and narrows
to a pointed tip.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from perception.leaf.config import DetectorConfig


@dataclass(frozen=True)
class BladeFit:
    """A fitted blade in the camera frame; see `LeafDetection` for the fields [m]."""

    position: np.ndarray
    rotation: np.ndarray
    dimensions: tuple[float, float, float]
    stem: np.ndarray
    tip: np.ndarray
    n_points: int
    score: float
    fill: float
    residual: float = 0.0  # RMS distance of the points from the fitted surface [m]


def principal_axes(points: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Centroid and (3, 3) right-handed axes (columns: major, minor, normal) of points [m]."""
    centroid = points.mean(axis=0)
    local = points - centroid
    _, vectors = np.linalg.eigh(local.T @ local)
    axes = vectors[:, ::-1].copy()
    if np.linalg.det(axes) < 0:
        axes[:, 2] *= -1
    return centroid, axes


def profile(u: np.ndarray, v: np.ndarray, n_bins: int) -> tuple[np.ndarray, np.ndarray]:
    """Cross-sections along u: (n_bins,) width [m] and middle [m] of v per bin (NaN if empty)."""
    lo, hi = u.min(), u.max()
    idx = np.minimum(((u - lo) / max(hi - lo, 1e-9) * n_bins).astype(np.int64), n_bins - 1)
    vmin = np.full(n_bins, np.inf)
    vmax = np.full(n_bins, -np.inf)
    np.minimum.at(vmin, idx, v)
    np.maximum.at(vmax, idx, v)
    width = np.full(n_bins, np.nan)
    middle = np.full(n_bins, np.nan)
    full = np.isfinite(vmin)
    width[full] = vmax[full] - vmin[full]
    middle[full] = 0.5 * (vmin[full] + vmax[full])
    return width, middle


def midline_slope(u: np.ndarray, v: np.ndarray, n_bins: int = 20) -> float:
    """Slope dv/du of the line through the middles of the blade's cross-sections [-]."""
    width, middle = profile(u, v, n_bins)
    centers = u.min() + (np.arange(n_bins) + 0.5) * (u.max() - u.min()) / n_bins
    use = np.isfinite(middle)
    use[: n_bins // 10] = use[-(n_bins // 7):] = False  # the ends are ragged
    if use.sum() < 4:
        return 0.0
    w, x, y = np.sqrt(width[use]), centers[use], middle[use]
    xm, ym = (w @ x) / w.sum(), (w @ y) / w.sum()
    denom = w @ (x - xm) ** 2
    return float(w @ ((x - xm) * (y - ym)) / denom) if denom > 0 else 0.0


def align_midrib(points: np.ndarray, frame=None) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Principal axes turned in the blade plane onto the midline of the cross-sections.

    Args:
        points: (N, 3) blade points [m].
        frame: their (centroid, axes, local points) from `principal_axes` if already known.

    Returns:
        centroid (3,) [m], axes (3, 3) (columns midrib, across, normal; right-handed) and the
        points in those axes (N, 3) [m].
    """
    if frame is None:
        centroid, axes = principal_axes(points)
        local = (points - centroid) @ axes
    else:
        centroid, axes, local = frame
    angle = np.arctan(midline_slope(local[:, 0], local[:, 1]))
    c, s = np.cos(angle), np.sin(angle)
    turn = np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])
    return centroid, axes @ turn, local @ turn


def petiole_run(u: np.ndarray, v: np.ndarray, config: DetectorConfig) -> tuple[int, float]:
    """Finds a thin stalk at one end of the leaf.

    Args:
        u: (N,) coordinate along the midrib [m].
        v: (N,) coordinate across it [m].
        config: `petiole_width` [m].

    Returns:
        end (-1 at low u, +1 at high u, 0 none) and the u where the blade starts [m].
    """
    span = float(u.max() - u.min())
    n_bins = int(np.clip(span / 0.0025, 8, 80))
    width, _ = profile(u, v, n_bins)
    step = span / n_bins
    best = (0, 0.0, 0)
    for end, w in ((-1, width), (1, width[::-1])):
        thin = np.nan_to_num(w, nan=0.0) < config.petiole_width
        run = int(np.argmin(thin)) if not thin.all() else n_bins
        blade_follows = run < n_bins - 2 and np.nanmax(w[run:run + 3]) > 2 * config.petiole_width
        if run * step >= config.petiole_length and blade_follows and run > best[2]:
            cut = u.min() + run * step if end < 0 else u.max() - run * step
            best = (end, float(cut), run)
    return best[0], best[1]


def width_cue(width: np.ndarray) -> float:
    """Evidence that the stem is at low u (> 0) or high u (< 0) from the end widths [-].

    Args:
        width: (20,) cross-section widths along u, from `profile` [m].
    """
    w = np.nan_to_num(width, nan=0.0)
    low, high = w[1:4].mean(), w[-4:-1].mean()
    return float(np.log((low + 1e-4) / (high + 1e-4)))


def fit_surface(u: np.ndarray, v: np.ndarray, h: np.ndarray) -> tuple[np.ndarray, float]:
    """Least-squares h = c0 + c1 u + c2 v + c3 u² + c4 uv + c5 v².

    Returns:
        The 6 coefficients, and the RMS distance of the points from the surface [m].
    """
    design = np.column_stack([np.ones_like(u), u, v, u * u, u * v, v * v])
    coef, residues, rank, _ = np.linalg.lstsq(design, h, rcond=None)
    if rank == 6 and len(residues):
        rms = float(np.sqrt(residues[0] / len(h)))
    else:
        rms = float(np.sqrt(np.mean((h - design @ coef) ** 2)))
    return coef, rms


def surface_point(coef: np.ndarray, u: float, v: float) -> np.ndarray:
    """(u, v, h(u, v)) on the fitted surface [m]."""
    h = coef @ np.array([1.0, u, v, u * u, u * v, v * v])
    return np.array([u, v, h])


def surface_normal(coef: np.ndarray, u: float, v: float) -> np.ndarray:
    """Unit normal of the fitted surface at (u, v), on the +h side."""
    du = coef[1] + 2 * coef[3] * u + coef[4] * v
    dv = coef[2] + coef[4] * u + 2 * coef[5] * v
    n = np.array([-du, -dv, 1.0])
    return n / np.linalg.norm(n)


def fill_ratio(u: np.ndarray, v: np.ndarray, cells: tuple[int, int] = (12, 8)) -> float:
    """Share of the length × width box's cells that hold points [0-1]."""
    n_cells = cells[0] * cells[1]
    iu = np.minimum(((u - u.min()) / max(np.ptp(u), 1e-9) * cells[0]).astype(int), cells[0] - 1)
    iv = np.minimum(((v - v.min()) / max(np.ptp(v), 1e-9) * cells[1]).astype(int), cells[1] - 1)
    return float(np.count_nonzero(np.bincount(iu * cells[1] + iv, minlength=n_cells))) / n_cells
