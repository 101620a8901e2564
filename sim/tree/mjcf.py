"""Add a procedural tree (wood, pot, leaves, leaf slots) to a PyMJCF scene.

Every leaf is drawn on `tree_foliage`, a static child of the `tree` body, whose geoms never
collide (or, on a bending shoot, on its twig's foliage body). The leaves the tool can touch are
carried at run time by hinged slots, dressed as the leaves around the current target
(`sim.leaves.LeafRegistry.assign`); severed leaves continue as free slots. Leaf collision
geoms touch the robot and the ground (see `control.robot.collision`), and each other and the
wood where they do not overlap at rest (`sim.leaves.touch`).

Measured costs that shaped this (MuJoCo 4.0.1, one core, per 2 ms step): every geom in a body
that has any collidable geom costs ~35 ns in collision detection even when it cannot collide,
so static leaves live in their own body whose geoms never collide (~12 ns each). A hinged leaf
costs ~0.5 us; joint limits would nearly double that, so the hinges are unlimited. Every
hinged body the broad phase sees costs more the denser they sit: 220 hinged leaves of the
indoor tree cost ~240 us of broad phase per step against ~30 us for 44, asleep or not; so the
number of hinged slots is fixed and they follow the target.

The shoots that carry leaves within reach bend (`sim.tree.chains`, `sim.tree.wood`): their
segments are chains of twig bodies on beam-theory springs, their static leaves drawn on them.
The trunk, scaffolds and secondaries stay static: 6-36 mm thick, they are 10-1000 times
stiffer than the 3-5 mm shoots.
"""

from __future__ import annotations

import numpy as np
from dm_control import mjcf

from control.robot import collision
from sim.tree import TreeSpec
from sim.tree.bark import bark_mesh
from sim.tree.chains import add_chains
from sim.tree.leaf_parts import (
    COLLISION_GROUP,
    VISUAL_GROUP,
    SlotDesign,
    add_blade_meshes,
    add_slot,
    add_static_leaf,
    half_mesh_name,
    mesh_name,
    msh_bytes,
)

BARK_RGBA = (0.36, 0.27, 0.2, 1.0)
POOL_PARK_DEPTH = 5.0  # [m] below the ground, where unused slots wait
WOOD_GROUP = 1  # the pot both renders and collides
# Wood is stiff: with MuJoCo's default soft contact (time constant 20 ms) the tool's gates,
# driven with hundreds of newtons through their linkage, sink a millimetre into a twig, the
# contact normal flips to the thin razor's face and the gates pass through it. The stiffest
# safe setting (a time constant of two time steps, MuJoCo's floor), with priority over the
# other geom's, holds them (measured on a 3 mm twig in the opening, at 2 and 4 ms steps).
WOOD_SOLIMP = [0.99, 0.999, 0.001, 0.5, 2.0]


def wood_contact(timestep: float) -> dict:
    """The wood's contact parameters (solref, solimp, priority) for a physics step [s]."""
    return dict(solref=[2.0 * timestep, 1.0], solimp=WOOD_SOLIMP, priority=1)


def pool_park_position(pos_world: np.ndarray, k: int) -> np.ndarray:
    """Where severed-leaf slot k waits, world frame [m]."""
    return np.asarray(pos_world, dtype=float) + np.array([0.0, 0.3 * k, -POOL_PARK_DEPTH])


def hinged_park_position(k: int) -> np.ndarray:
    """Where hinged slot k waits, tree frame [m]."""
    return np.array([0.3 * (k % 10), 0.3 * (k // 10) + 1.0, -POOL_PARK_DEPTH])


def _add_materials(asset) -> None:
    asset.add("material", name="tree_leaf", specular=0.25, shininess=0.4, reflectance=0.0)
    asset.add("material", name="tree_bark", rgba=BARK_RGBA, specular=0.05)
    asset.add("material", name="tree_pot", rgba=(0.55, 0.3, 0.2, 1.0), specular=0.1)
    asset.add("material", name="tree_soil", rgba=(0.22, 0.16, 0.11, 1.0), specular=0.0)


def _add_wood(root, body, tree: TreeSpec, bending: set[int], contact: dict) -> None:
    """Bark (one visual mesh), static trunk and branch capsules, pot and soil, on `body`.

    The segments in `bending` are on their twig bodies instead.
    """
    verts, faces = bark_mesh(np.array([b.start for b in tree.branches]),
                             np.array([b.end for b in tree.branches]),
                             np.array([b.radius for b in tree.branches]))
    root.asset.add("mesh", name="tree_bark_mesh", inertia="shell",
                   file=mjcf.Asset(msh_bytes(verts, faces), ".msh"))
    body.add("geom", name="bark", type="mesh", mesh="tree_bark_mesh", material="tree_bark",
             group=VISUAL_GROUP, contype=0, conaffinity=0)
    for b in tree.branches:
        if b.index in bending:
            continue
        name = "trunk" if b.index == 0 else f"branch_{b.index:03d}"
        body.add("geom", name=name, type="capsule", fromto=np.concatenate([b.start, b.end]),
                 size=[b.radius], rgba=BARK_RGBA, group=COLLISION_GROUP,
                 contype=collision.WOOD_CONTYPE, conaffinity=collision.WOOD_CONAFFINITY,
                 **contact)
    if tree.pot is not None:
        p = tree.pot
        body.add("geom", name="pot", type="cylinder", size=[p.radius, 0.5 * p.height],
                 pos=[0, 0, 0.5 * p.height], material="tree_pot", group=WOOD_GROUP,
                 contype=collision.WOOD_CONTYPE, conaffinity=collision.WOOD_CONAFFINITY)
        body.add("geom", name="soil", type="cylinder", size=[0.94 * p.radius, 0.002],
                 pos=[0, 0, p.soil], material="tree_soil", group=VISUAL_GROUP,
                 contype=0, conaffinity=0)


def add_tree(root: mjcf.RootElement, tree: TreeSpec, pos_world, yaw: float,
             reachable: np.ndarray, n_hinged: int = 48, n_pool: int = 8,
             design: SlotDesign | None = None, bending: np.ndarray | None = None,
             timestep: float = 0.002) -> None:
    """Add the tree directly into a scene root (free slots must be world children).

    Names: body `tree` (static, at pos_world and yaw) holds the `bark` visual mesh, collision
    capsules `trunk` and `branch_{j:03d}`, `pot` and `soil`; its static child `tree_foliage`
    holds every leaf's `leaf_{i:03d}_blade` (mesh, group 2) and `leaf_{i:03d}_petiole` (box,
    group 2), except on the bending shoots, whose capsules and leaves are on their twig bodies
    (`sim.tree.chains`). Hinged slots `hinged_{k}` (children of `tree`, waiting 5 m below it) and
    severed-leaf slots `severed_{k}` (world children, free joint, weightless until used) are
    named as in `sim.tree.leaf_parts.add_slot`. Leaf i has meshes `leaf_{i:03d}_mesh` and, when
    reachable, its halves `leaf_{i:03d}_mesh_base` and `_mesh_tip`.

    Args:
        root: Scene root; gets materials, the meshes, the `tree` body and the slots.
        tree: Grown tree.
        pos_world: (3,) position of the tree frame's origin in the world [m].
        yaw: Rotation of the tree about the world z axis [rad].
        reachable: (n_leaves,) bool; leaves a slot may carry (they get half meshes).
        n_hinged: Number of hinged slots.
        n_pool: Number of free slots for severed leaves.
        design: the slots' hinges and collision boxes; the full design if None.
        bending: (S,) which of `tree.shoots` bend (`sim.tree.chains`); None: none.
        timestep: the physics step [s] (the twigs' armature depends on it).
    """
    reachable = np.asarray(reachable, dtype=bool)
    if reachable.shape != (len(tree.leaves),):
        raise ValueError(f"reachable must have shape ({len(tree.leaves)},), "
                         f"got {reachable.shape}")
    if n_pool < 0 or n_hinged < 0:
        raise ValueError(f"n_hinged and n_pool must be >= 0, got {n_hinged}, {n_pool}")
    _add_materials(root.asset)
    for leaf in tree.leaves:
        add_blade_meshes(root.asset, leaf, bool(reachable[leaf.index]))
    body = root.worldbody.add("body", name="tree", pos=np.asarray(pos_world, dtype=float),
                              quat=[np.cos(0.5 * yaw), 0.0, 0.0, np.sin(0.5 * yaw)])
    bends = np.zeros(len(tree.shoots), dtype=bool) if bending is None else np.asarray(bending)
    if bends.shape != (len(tree.shoots),):
        raise ValueError(f"bending must have shape ({len(tree.shoots)},), got {bends.shape}")
    contact = wood_contact(timestep)
    on_twigs = add_chains(body, tree, bends, timestep, contact)
    _add_wood(root, body, tree, on_twigs, contact)
    foliage = body.add("body", name="tree_foliage")
    for leaf in tree.leaves:
        if leaf.branch not in on_twigs:
            add_static_leaf(foliage, leaf)
    first = np.flatnonzero(reachable)
    placeholder = half_mesh_name(int(first[0]), 0) if first.size else mesh_name(0)
    for k in range(n_hinged):
        add_slot(body, f"hinged_{k}", hinged_park_position(k), False, placeholder, design)
    for k in range(n_pool):
        add_slot(root.worldbody, f"severed_{k}", pool_park_position(pos_world, k), True,
                 placeholder, design)
