"""Which leaves the robot can touch along a trajectory: the ones to hinge for it.

The robot's collision geoms (the arm's links, the tool, the camera) are swept along the
trajectory (forward kinematics of the full twin on a scratch state). Each leaf is bounded by
three capsules: its petiole, and each blade half around the chord of its midrib (base to
middle, middle to tip), wide enough to hold that half's drawn mesh, so they hold its convex
hull too, folded or twisted. A leaf can be touched when one of these comes within `margin` of
a geom's true shape at some sample: spheres and capsules exactly, cylinders exactly, boxes and
meshes by their oriented bounding boxes (`model.geom_aabb`, in the geom's frame).

Three passes keep it fast: the box around every swept geom's bounding sphere, then each leaf's
bounding sphere against each geom's shape at each sample, then the capsules (as spheres along
them) on the pairs left. The leaves are returned nearest to the trajectory's end first, so the
hinged slots go to the leaves around the target when there are more than slots.
"""

from __future__ import annotations

import weakref

import mujoco
import numpy as np

from sim.leaves import LeafRegistry
from sim.tree import blade
from sim.world import without_sleep

SLACK = 1e-6  # [m] added to the coarse tests, so rounding never drops a leaf the fine one keeps
# Clearance [m] a leaf may come to the robot and still be left static. It covers what the swept
# poses miss: between two kept samples no joint turns more than `THIN_STEP`, and a point of the
# robot lies at most 1.0, 0.9, 0.5, 0.3, 0.25, 0.2 m from joints 1-6 (the JACO2's DH lengths
# D2-D6 = 0.41, 0.21, 0.07, 0.07, 0.16 m plus the tool, shared/reference/hardware.md), so it
# moves at most 3.2 cm between samples and is within 1.6 cm of one; plus the arm's tracking
# error along the trajectory (a few mm) and a static leaf on a bending twig swaying while its
# hinged neighbours push it. 3 cm holds them.
MARGIN = 0.03
THIN_STEP = 0.01  # [rad] the largest joint's motion between kept samples
POINTS_PER_SEGMENT = 5  # spheres along each leaf capsule in the fine pass
_SPHERE, _CAPSULE, _CYLINDER = (int(mujoco.mjtGeom.mjGEOM_SPHERE),
                                int(mujoco.mjtGeom.mjGEOM_CAPSULE),
                                int(mujoco.mjtGeom.mjGEOM_CYLINDER))
_SHAPES: weakref.WeakKeyDictionary = weakref.WeakKeyDictionary()  # registry -> `_shapes`


def leaves_along(model: mujoco.MjModel, data: mujoco.MjData, leaves: LeafRegistry,
                 qpos_index: np.ndarray, positions: np.ndarray, tool_geoms: np.ndarray,
                 margin: float = MARGIN) -> np.ndarray:
    """Leaves the robot's `tool_geoms` can touch along joint positions `positions` (T, 6).

    Args:
        model: the twin.
        data: its state (the leaves' poses are read from it).
        leaves: its leaf registry.
        qpos_index: (6,) the arm joints' qpos addresses.
        positions: (T, 6) the trajectory's joint positions [rad], in order.
        tool_geoms: the moving collision geoms (the arm's links, the tool, the camera).
        margin: clearance [m] within which a leaf counts as touchable (`MARGIN`).

    Returns:
        Leaf indices (attached ones), the one nearest the trajectory's end first.
    """
    positions = np.asarray(positions, dtype=float)
    geoms = np.asarray(tool_geoms, dtype=int)
    if len(geoms) == 0:
        return np.zeros(0, dtype=int)
    pos, mat = _poses(model, data, qpos_index, positions[_thin(positions)], geoms)
    ends, radii = leaf_capsules(model, data, leaves)
    centres, reach = _bounds(ends, radii)
    candidates = _near_sweep(pos, model.geom_rbound[geoms], centres, reach, margin)
    candidates = candidates[leaves.pool.slot_of_leaf[candidates] < 0]
    touch = _touching(model, geoms, pos, mat, ends, radii, centres, reach, candidates, margin)
    end = pos[-1].mean(axis=0)
    return touch[np.argsort(np.linalg.norm(centres[touch] - end, axis=1), kind="stable")]


def leaves_near(model: mujoco.MjModel, data: mujoco.MjData, leaves: LeafRegistry,
                around: np.ndarray, margin: float = MARGIN) -> np.ndarray:
    """Attached leaves a leaf of `around` can touch when it is pushed by up to `margin`.

    The leaves the robot touches move, and what they can touch in turn must collide with them:
    a leaf counts when one of its capsules comes within `margin` of one of an `around` leaf's
    (the same capsules and fine pass as `leaves_along`, with the other leaf's capsules in place
    of the robot's shapes).

    Returns:
        Leaf indices not in `around`, nearest to an `around` leaf first.
    """
    around = np.asarray(around, dtype=int)
    if len(around) == 0:
        return np.zeros(0, dtype=int)
    ends, radii = leaf_capsules(model, data, leaves)
    centres, reach = _bounds(ends, radii)
    apart = np.linalg.norm(centres[:, None] - centres[None, around], axis=-1)  # (N, A)
    close = apart - reach[:, None] - reach[None, around] < margin + SLACK
    close[around] = False
    close[leaves.pool.slot_of_leaf >= 0] = False
    pair_leaf, pair_other = np.nonzero(close)
    if len(pair_leaf) == 0:
        return np.zeros(0, dtype=int)
    points, cover = _capsule_spheres(ends, radii, pair_leaf)  # this leaf's capsules
    other = around[pair_other]
    gap = np.full(points.shape[:3], np.inf)
    for c in range(3):  # each capsule of the other leaf
        seg_a = ends[other, c, 0][:, None, None]
        seg_b = ends[other, c, 1][:, None, None]
        gap = np.minimum(gap, _segment_distance(points, seg_a, seg_b) - radii[other, c, None, None])
    hit = np.any(gap - cover[..., None] < margin, axis=(1, 2))
    leaf, nearest = pair_leaf[hit], apart[pair_leaf[hit], pair_other[hit]]
    order = np.argsort(nearest, kind="stable")
    _, first = np.unique(leaf[order], return_index=True)
    return leaf[order][np.sort(first)]


def leaf_capsules(model: mujoco.MjModel, data: mujoco.MjData,
                  leaves: LeafRegistry) -> tuple[np.ndarray, np.ndarray]:
    """Every leaf's petiole and blade-half capsules in the world now.

    Returns:
        ends (N, 3, 2, 3) [m]: the petiole (start, blade base), the base half (blade base,
        middle), the tip half (middle, tip); radii (N, 3) [m].
    """
    frames = leaves.frames
    n = leaves.n_leaves
    idx = np.arange(n)
    start, base = leaves.petioles(data, idx)
    middle, radii = _shapes(model, leaves)
    halves = np.stack([frames.station_points[:, 0], middle, middle,
                       frames.station_points[:, -1]], axis=1)  # (N, 4, 3) centre frame
    world = leaves.blade_points(data, halves, np.array([False, False, True, True]), idx)
    ends = np.stack([np.stack([start, base], axis=1), world[:, 0:2], world[:, 2:4]], axis=1)
    return ends, radii


def _middles(leaves: LeafRegistry) -> np.ndarray:
    """(N, 3) the midrib's middle (x = 0) in each blade's centre frame [m]."""
    heights = [blade.midrib_height(np.zeros(1), leaf.length, leaf.droop)[0]
               for leaf in leaves.tree.leaves]
    return np.column_stack([np.zeros((len(heights), 2)), heights])


def _shapes(model: mujoco.MjModel,
            leaves: LeafRegistry) -> tuple[np.ndarray, np.ndarray]:
    """The midribs' middles (`_middles`) and the capsules' radii (N, 3) [m], once per registry.

    The petiole's is its drawn box's half diagonal across; a half's is the farthest vertex of
    that half's drawn mesh from its midrib chord, so the capsule holds the mesh's hull.
    """
    if leaves in _SHAPES:
        return _SHAPES[leaves]
    size = model.geom_size[leaves.frames.static_geoms[:, 1]]
    petiole = np.linalg.norm(np.sort(size, axis=1)[:, :2], axis=1)
    middles = _middles(leaves)
    out = np.empty((leaves.n_leaves, 3))
    out[:, 0] = petiole
    for i, leaf in enumerate(leaves.tree.leaves):
        template = blade.TEMPLATE_BY_NAME[leaf.template]
        stations = leaves.frames.station_points[i]
        for half, (a, b) in enumerate(((stations[0], middles[i]), (middles[i], stations[-1]))):
            vertices = blade.blade_half_mesh(leaf.length, leaf.width, template, leaf.droop,
                                             leaf.fold, half)[0]
            out[i, 1 + half] = _segment_distance(vertices, a, b).max()
    _SHAPES[leaves] = middles, out
    return middles, out


def _capsule_spheres(ends: np.ndarray, radii: np.ndarray,
                     leaf: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Spheres along the capsules of leaves `leaf` (P,): centres (P, 3, K, 3) and radii (P, 3).

    `POINTS_PER_SEGMENT` centres along each capsule, each sphere the capsule's radius plus half
    their spacing, so together they hold the capsule.
    """
    s = np.linspace(0.0, 1.0, POINTS_PER_SEGMENT)
    a, b = ends[leaf, :, 0], ends[leaf, :, 1]  # (P, 3, 3)
    points = a[:, :, None] + s[None, None, :, None] * (b - a)[:, :, None]
    spacing = np.linalg.norm(b - a, axis=-1) / (POINTS_PER_SEGMENT - 1)
    return points, radii[leaf] + 0.5 * spacing


def _segment_distance(points: np.ndarray, a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Distances [m] of `points` (..., 3) from segments a-b (broadcast, (..., 3) each)."""
    ab = b - a
    t = np.clip(np.sum((points - a) * ab, axis=-1)
                / np.maximum(np.sum(ab * ab, axis=-1), 1e-18), 0.0, 1.0)
    return np.linalg.norm(points - a - t[..., None] * ab, axis=-1)


def _bounds(ends: np.ndarray, radii: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Each leaf's bounding sphere around its capsules: centres (N, 3), radii (N,) [m]."""
    centres = ends.reshape(len(ends), -1, 3).mean(axis=1)
    far = np.linalg.norm(ends - centres[:, None, None], axis=-1) + radii[..., None]
    return centres, far.reshape(len(ends), -1).max(axis=1)


def _near_sweep(pos: np.ndarray, rbound: np.ndarray, centres: np.ndarray, reach: np.ndarray,
                margin: float) -> np.ndarray:
    """Leaves whose bounding spheres come near the box around every swept bounding sphere."""
    low = (pos - rbound[None, :, None]).min(axis=(0, 1))
    high = (pos + rbound[None, :, None]).max(axis=(0, 1))
    outside = np.linalg.norm(np.maximum(np.maximum(low - centres, centres - high), 0.0), axis=1)
    return np.flatnonzero(outside < reach + margin + SLACK)


def _touching(model: mujoco.MjModel, geoms: np.ndarray, pos: np.ndarray, mat: np.ndarray,
              ends: np.ndarray, radii: np.ndarray, centres: np.ndarray, reach: np.ndarray,
              candidates: np.ndarray, margin: float) -> np.ndarray:
    """The candidate leaves one of whose capsules comes within `margin` of a geom's shape."""
    if len(candidates) == 0:
        return np.zeros(0, dtype=int)
    # Pass 2: each leaf's bounding sphere against each geom's shape at each sample.
    coarse = (np.linalg.norm(centres[candidates, None, None] - pos[None], axis=-1)
              - model.geom_rbound[geoms])  # (L, T, G)
    pair_leaf, pair_t, pair_geom = np.nonzero(coarse < reach[candidates, None, None]
                                              + margin + SLACK)
    pair_leaf = candidates[pair_leaf]
    gap = _shape_distance(model, geoms[pair_geom], pos[pair_t, pair_geom],
                          mat[pair_t, pair_geom], centres[pair_leaf])
    keep = gap < reach[pair_leaf] + margin + SLACK
    pair_geom, pair_t, pair_leaf = pair_geom[keep], pair_t[keep], pair_leaf[keep]
    # Pass 3: spheres along the leaf's capsules.
    points, cover = _capsule_spheres(ends, radii, pair_leaf)
    P = len(pair_leaf)
    K = 3 * POINTS_PER_SEGMENT
    gap = _shape_distance(model, np.repeat(geoms[pair_geom], K),
                          np.repeat(pos[pair_t, pair_geom], K, axis=0),
                          np.repeat(mat[pair_t, pair_geom], K, axis=0),
                          points.reshape(-1, 3)).reshape(P, 3, POINTS_PER_SEGMENT)
    hit = np.any(gap - cover[..., None] < margin, axis=(1, 2))
    return np.unique(pair_leaf[hit])


def _shape_distance(model: mujoco.MjModel, geom: np.ndarray, pos: np.ndarray, mat: np.ndarray,
                    points: np.ndarray) -> np.ndarray:
    """(P,) distance [m] of each point from its geom's shape (negative inside a round one).

    Spheres, capsules and cylinders exactly; every other type (boxes, meshes) by its oriented
    bounding box `geom_aabb` (exact for a box), 0 inside.
    """
    local = np.einsum("pji,pj->pi", mat, points - pos)  # the geom's frame
    kind, size = model.geom_type[geom], model.geom_size[geom]
    aabb = model.geom_aabb[geom]
    outside = np.maximum(np.abs(local - aabb[:, :3]) - aabb[:, 3:], 0.0)
    out = np.linalg.norm(outside, axis=1)
    sphere = kind == _SPHERE
    out[sphere] = np.linalg.norm(local[sphere], axis=1) - size[sphere, 0]
    cap = kind == _CAPSULE
    axis = np.clip(local[cap, 2], -size[cap, 1], size[cap, 1])
    out[cap] = np.linalg.norm(local[cap] - np.column_stack(
        [np.zeros((cap.sum(), 2)), axis]), axis=1) - size[cap, 0]
    cyl = kind == _CYLINDER
    radial = np.maximum(np.linalg.norm(local[cyl, :2], axis=1) - size[cyl, 0], 0.0)
    axial = np.maximum(np.abs(local[cyl, 2]) - size[cyl, 1], 0.0)
    out[cyl] = np.hypot(radial, axial)
    return out


def _poses(model: mujoco.MjModel, data: mujoco.MjData, qpos_index: np.ndarray,
           positions: np.ndarray, geoms: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """World positions (T, G, 3) [m] and rotations (T, G, 3, 3) of `geoms` at each sample."""
    scratch = mujoco.MjData(model)
    scratch.qpos[:] = data.qpos
    pos = np.empty((len(positions), len(geoms), 3))
    mat = np.empty((len(positions), len(geoms), 3, 3))
    with without_sleep(model):
        for t, q in enumerate(positions):
            scratch.qpos[qpos_index] = q
            mujoco.mj_kinematics(model, scratch)
            pos[t] = scratch.geom_xpos[geoms]
            mat[t] = scratch.geom_xmat[geoms].reshape(-1, 3, 3)
    return pos, mat


def _thin(positions: np.ndarray, step: float = THIN_STEP) -> np.ndarray:
    """Indices of configurations at least `step` [rad] apart in the largest joint, ends kept."""
    keep, last = [0], positions[0]
    for i in range(1, len(positions)):
        if np.max(np.abs(positions[i] - last)) >= step:
            keep.append(i)
            last = positions[i]
    if keep[-1] != len(positions) - 1:
        keep.append(len(positions) - 1)
    return np.array(keep)
