"""Which hinged leaves touch each other: leaf-on-leaf contact without the rest-pose overlaps.

Leaves of a grown crown often overlap where they rest (a whorl's petioles start at one point,
blades lie across each other). Letting those pairs collide would shove the crown apart as soon
as it is hinged (measured: tips moved up to 5 cm). So contact is enabled between hinged leaves
that can touch (`near`) but do not overlap at rest, and disabled for the overlapping pairs.

MuJoCo makes a contact when (contype1 & conaffinity2) or (contype2 & conaffinity1) is non-zero.
Each hinged leaf gets one colour bit in its contype besides `LEAF` (so the robot still touches
it); its conaffinity holds `GROUND` and the colours of the leaves it may touch. Two leaves may
share a colour unless that would let an overlapping pair touch; a greedy colouring finds the
colours. Severed leaves keep their masks and add the `POOL` bit to both, so they also touch
each other (the leaves retained in a cavity stack up).

Hinged leaves touch the wood the same way: each collision geom of a hinged leaf that does not
overlap wood at rest gets `WOOD` in its conaffinity (`wood_overlaps`), so a pushed blade meets
the twigs and branches around it; the petiole, which grows out of its shoot, never does.
"""

from __future__ import annotations

from collections.abc import Iterable

import mujoco
import numpy as np

from control.robot import collision
from sim.world import without_sleep

POOL = 1 << 4  # severed leaves: bits 0-3 are ROBOT, LEAF, WOOD, GROUND
FIRST_COLOUR_BIT = 5
N_COLOURS = 26  # bits 5..30 (bit 31 is the sign of MuJoCo's int32 masks)
NEAR_GAP = 0.05  # [m] leaves whose reach spheres come this close may touch


def _pairs(pairs: Iterable[tuple[int, int]]) -> set[tuple[int, int]]:
    return {(min(a, b), max(a, b)) for a, b in pairs if a != b}


def colour_leaves(n: int, overlap, near) -> tuple[np.ndarray, set[tuple[int, int]]]:
    """Colours n leaves so that every near, non-overlapping pair can touch and no overlap can.

    Args:
        n: number of leaves (0..n-1).
        overlap: pairs (i, j) that overlap at rest.
        near: pairs that can come into contact (overlapping pairs may be among them).

    Returns:
        colours (n,) in 0..N_COLOURS-1, and the near pairs left without contact because the
        colours ran out (empty in practice).
    """
    overlap, touch = _pairs(overlap), _pairs(near) - _pairs(overlap)
    partners: list[set[int]] = [set() for _ in range(n)]
    blockers: list[set[int]] = [set() for _ in range(n)]
    for pairs, sets in ((touch, partners), (overlap, blockers)):
        for i, j in pairs:
            sets[i].add(j)
            sets[j].add(i)
    # i and k may not share a colour when k overlaps a leaf that touches i, or i and k overlap.
    conflicts = [set(blockers[i]) for i in range(n)]
    for i in range(n):
        for j in partners[i]:
            for k in blockers[j]:
                conflicts[i].add(k)
                conflicts[k].add(i)
    colours = np.full(n, -1)
    untouched: set[tuple[int, int]] = set()
    for i in sorted(range(n), key=lambda i: -len(conflicts[i])):
        used = {colours[k] for k in conflicts[i] if colours[k] >= 0}
        free = [c for c in range(N_COLOURS) if c not in used]
        colours[i] = free[0] if free else 0
        if not free:
            untouched |= {(min(i, j), max(i, j)) for j in partners[i]}
    return colours, untouched


def masks(colours: np.ndarray, near, overlap, untouched=()) -> tuple[np.ndarray, np.ndarray]:
    """The contype and conaffinity of each coloured leaf's geoms.

    Args:
        colours: (n,) from `colour_leaves`.
        near: pairs that can touch.
        overlap: pairs that overlap at rest.
        untouched: near pairs to leave without contact.

    Returns:
        contype (n,), conaffinity (n,) int32.
    """
    bits = (1 << (FIRST_COLOUR_BIT + np.asarray(colours))).astype(np.int64)
    contype = collision.LEAF_CONTYPE | bits
    conaffinity = np.full(len(colours), collision.GROUND, dtype=np.int64)
    for i, j in _pairs(near) - _pairs(overlap) - _pairs(untouched):
        conaffinity[i] |= bits[j]
        conaffinity[j] |= bits[i]
    return contype.astype(np.int32), conaffinity.astype(np.int32)


def touching(contype: np.ndarray, conaffinity: np.ndarray, i: int, j: int) -> bool:
    """Whether MuJoCo would make contacts between leaves i and j with these masks."""
    return bool((contype[i] & conaffinity[j]) or (contype[j] & conaffinity[i]))


def near_pairs(centres: np.ndarray, radii: np.ndarray, gap: float = NEAR_GAP):
    """Pairs of leaves whose spheres (blade centre, half length plus petiole) come within gap."""
    d = np.linalg.norm(centres[:, None] - centres[None], axis=2)
    i, j = np.nonzero(np.triu(d < radii[:, None] + radii[None] + gap, 1))
    return list(zip(i.tolist(), j.tolist(), strict=True))


def overlaps(model: mujoco.MjModel, scratch: mujoco.MjData, qpos: np.ndarray,
             geoms: list[np.ndarray]) -> list[tuple[int, int]]:
    """Pairs of leaves whose collision geoms overlap in the pose `qpos`.

    Every listed geom is made to collide with every other for one collision pass on `scratch`;
    the masks are put back.

    Args:
        model: the model (masks restored on return).
        scratch: a spare MjData of the model.
        qpos: the configuration to test [model units].
        geoms: per leaf, its collision geom ids.
    """
    every = np.concatenate(geoms) if geoms else np.zeros(0, dtype=int)
    saved = model.geom_contype[every].copy(), model.geom_conaffinity[every].copy()
    bodies = np.unique(model.geom_bodyid[every])
    saved_bodies = model.body_contype[bodies].copy(), model.body_conaffinity[bodies].copy()
    owner = np.full(model.ngeom, -1)
    for leaf, g in enumerate(geoms):
        owner[g] = leaf
    try:
        model.geom_contype[every] = model.geom_conaffinity[every] = POOL
        model.body_contype[bodies] = model.body_conaffinity[bodies] = POOL
        scratch.qpos[:] = qpos
        with without_sleep(model):
            mujoco.mj_kinematics(model, scratch)
            mujoco.mj_collision(model, scratch)
        found = owner[scratch.contact.geom[: scratch.ncon]]
    finally:
        model.geom_contype[every], model.geom_conaffinity[every] = saved
        model.body_contype[bodies], model.body_conaffinity[bodies] = saved_bodies
    both = found[(found >= 0).all(axis=1)]
    return [(int(a), int(b)) for a, b in both if a != b]


def wood_overlaps(model: mujoco.MjModel, scratch: mujoco.MjData, qpos: np.ndarray,
                  geoms: np.ndarray) -> set[int]:
    """The geoms among `geoms` that overlap wood (`collision.WOOD` geoms) in the pose `qpos`.

    One collision pass on `scratch` in which only `geoms` and the wood can collide, with each
    other; the masks are put back.
    """
    wood = np.flatnonzero(model.geom_contype == collision.WOOD_CONTYPE)
    if not len(geoms) or not len(wood):
        return set()
    every = np.concatenate([geoms, wood])
    saved = model.geom_contype[every].copy(), model.geom_conaffinity[every].copy()
    bodies = np.unique(model.geom_bodyid[every])
    saved_bodies = model.body_contype[bodies].copy(), model.body_conaffinity[bodies].copy()
    others = np.setdiff1d(np.flatnonzero(model.geom_contype | model.geom_conaffinity), every)
    saved_others = model.geom_contype[others].copy(), model.geom_conaffinity[others].copy()
    try:
        model.geom_contype[others] = model.geom_conaffinity[others] = 0
        model.geom_contype[geoms], model.geom_conaffinity[geoms] = POOL, 0
        model.geom_contype[wood], model.geom_conaffinity[wood] = 0, POOL
        model.body_contype[bodies] = model.body_conaffinity[bodies] = POOL
        scratch.qpos[:] = qpos
        with without_sleep(model):
            mujoco.mj_kinematics(model, scratch)
            mujoco.mj_collision(model, scratch)
        found = scratch.contact.geom[: scratch.ncon].ravel()
    finally:
        model.geom_contype[others], model.geom_conaffinity[others] = saved_others
        model.geom_contype[every], model.geom_conaffinity[every] = saved
        model.body_contype[bodies], model.body_conaffinity[bodies] = saved_bodies
    return set(np.intersect1d(found, geoms).tolist())


def set_masks(model: mujoco.MjModel, slot, geoms: np.ndarray, contype: int,
              conaffinity: int) -> None:
    """Gives a slot's colliding geoms and both its bodies the masks."""
    model.geom_contype[geoms], model.geom_conaffinity[geoms] = contype, conaffinity
    for body in (slot.body, slot.tip_body):
        model.body_contype[body] = contype
        model.body_conaffinity[body] = conaffinity


def apply(registry, data: mujoco.MjData) -> None:
    """Leaf-on-leaf contact between a registry's hinged leaves, except where they overlap."""
    reg, model = registry, registry.model
    leaves = np.flatnonzero(reg.dynamic & (reg.pool.slot_of_leaf < 0))
    ids = [reg.hinged.ids[reg.hinged.slot_of_leaf[i]] for i in leaves]
    geoms = [slot.collision_geoms[model.geom_contype[slot.collision_geoms] != 0]
             for slot in ids]
    overlap = overlaps(model, reg._scratch, data.qpos, geoms)
    tree = reg.tree.leaves
    radii = np.array([0.5 * tree[i].length + tree[i].petiole_length for i in leaves])
    near = near_pairs(reg.poses(data)[0][leaves], radii)
    colours, untouched = colour_leaves(len(leaves), overlap, near)
    contype, conaffinity = masks(colours, near, overlap, untouched)
    reg.contype[:], reg.conaffinity[:] = collision.LEAF_CONTYPE, collision.LEAF_CONAFFINITY
    reg.contype[leaves], reg.conaffinity[leaves] = contype, conaffinity
    reg.untouched = [(int(leaves[a]), int(leaves[b])) for a, b in untouched]
    at_rest_in_wood = wood_overlaps(model, reg._scratch, data.qpos,
                                    np.concatenate(geoms) if geoms else np.zeros(0, dtype=int))
    for slot, g, i in zip(ids, geoms, leaves, strict=True):
        set_masks(model, slot, g, reg.contype[i], reg.conaffinity[i])
        free = np.array([x for x in g if x != slot.petiole_collision
                         and x not in at_rest_in_wood], dtype=int)
        if len(free):
            model.geom_conaffinity[free] |= collision.WOOD
            for body in (slot.body, slot.tip_body):
                model.body_conaffinity[body] |= collision.WOOD
