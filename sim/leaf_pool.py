"""Severing for `LeafRegistry`: swap an attached leaf for a pooled free body, and undo it all.

The pooled body `severed_{k}` is framed at the blade centre. At sever time it takes the leaf's
mesh (geom_dataid), colour, collision box, a petiole stub from the cut to the blade, the blade's
mass and inertia, air drag, and the leaf's pose and velocity; gravity compensation is switched
off so it falls. The attached blade is hidden and stops colliding; a cut through the petiole
leaves the stump on the tree. A cut through the blade moves the whole blade (meshes are not
split) and records a negative stem length.
"""

from __future__ import annotations

import mujoco
import numpy as np

from sim import leaf_mjcf, leaf_shape
from sim import leaf_sever as surgery


class PoolMixin:
    """Pool bookkeeping and `sever` / `reset`; mixed into LeafRegistry."""

    def _init_pool(self) -> None:
        m, f = self.model, self.frames
        bodies = []
        while (b := mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_BODY, f"severed_{len(bodies)}")) >= 0:
            bodies.append(b)
        self.pool_body = np.array(bodies, dtype=int)
        self.pool_geoms = np.array([[m.geom(f"severed_{k}_{s}").id
                                     for s in ("blade", "blade_collision", "petiole",
                                               "petiole_collision")]
                                    for k in range(len(bodies))], dtype=int).reshape(-1, 4)
        joints = [m.joint(f"severed_{k}_free").id for k in range(len(bodies))]
        self._pool_qpos = m.jnt_qposadr[joints].astype(int)
        self._pool_dof = m.jnt_dofadr[joints].astype(int)
        self.slot_of_leaf = np.full(self.n_leaves, -1)
        self.leaf_of_slot = np.full(len(bodies), -1)
        self.stem_length = np.full(self.n_leaves, np.nan)
        base = np.full(m.ngeom, -1)
        owner = np.broadcast_to(np.arange(self.n_leaves)[:, None], f.geoms.shape)
        base[f.geoms[f.geoms >= 0]] = owner[f.geoms >= 0]
        self._base_leaf_of_geom = base
        geoms = np.concatenate([f.geoms[f.geoms >= 0], self.pool_geoms.ravel()])
        dofs = (self._pool_dof[:, None] + np.arange(6)).ravel()
        self._snapshot = surgery.Snapshot(m, geoms, self.pool_body, dofs)

    def sever(self, data: mujoco.MjData, leaf_index: int, cut_point_world) -> int:
        """Cut a leaf off: it continues as a pooled free body with the same pose and velocity.

        Mutates the model (geom/body fields, see `sim.leaf_sever`) and data (the slot's free
        joint), then runs mj_forward. `reset` undoes it.

        Args:
            data: Current MjData of this model.
            leaf_index: Leaf to cut.
            cut_point_world: (3,) where the cut crosses the leaf [m]; projected onto the
                petiole (clean cut, a stub stays on the leaf) or the midrib (blade cut).

        Returns:
            The pool slot k (body `severed_{k}`).

        Raises:
            IndexError: Leaf index out of range.
            ValueError: The leaf is already severed.
            RuntimeError: Every pool slot is in use.
        """
        i = self._check_severable(int(leaf_index))
        k = int(np.flatnonzero(self.leaf_of_slot < 0)[0])
        m, leaf = self.model, self.tree.leaves[i]
        mujoco.mj_forward(m, data)
        centers, R, _, _ = self.poses(data)
        truth = self.ground_truth(data)[i]
        stem = surgery.cut_parameter(np.asarray(cut_point_world, dtype=float),
                                     truth.petiole_base, truth.blade_base, R[i], leaf.length)
        stem_dir = R[i].T @ (truth.blade_base - truth.petiole_base)
        stem_dir /= max(np.linalg.norm(stem_dir), 1e-12)
        twist = self._velocity_at(data, int(self.frames.carrier[i]), centers[i])
        self._dress_slot(k, i, stem, stem_dir)
        self._leave_stump(i, stem)
        surgery.set_free_pose(m, data, self._pool_qpos[k], self._pool_dof[k], centers[i], R[i],
                              twist)
        self.frames.move_to_pool(i, self.pool_body[k], leaf, stem, stem_dir)
        self.slot_of_leaf[i], self.leaf_of_slot[k], self.stem_length[i] = k, i, stem
        self.leaf_of_geom[self.pool_geoms[k]] = i
        mujoco.mj_forward(m, data)
        return k

    def _velocity_at(self, data, body: int, point: np.ndarray) -> np.ndarray:
        """(angular, linear) velocity of a body at a world point, world axes."""
        twist = np.empty(6)
        mujoco.mj_objectVelocity(self.model, data, mujoco.mjtObj.mjOBJ_XBODY, body, twist, 0)
        twist[3:] += np.cross(twist[:3], point - data.xpos[body])
        return twist

    def _check_severable(self, i: int) -> int:
        if not 0 <= i < self.n_leaves:
            raise IndexError(f"leaf index {i} out of range 0..{self.n_leaves - 1}")
        if self.slot_of_leaf[i] >= 0:
            raise ValueError(f"leaf {i} is already severed (pool slot {self.slot_of_leaf[i]})")
        if not np.any(self.leaf_of_slot < 0):
            raise RuntimeError(f"severed-leaf pool exhausted: all {len(self.leaf_of_slot)} slots "
                               f"hold leaves {self.leaf_of_slot.tolist()}; add the tree with a "
                               "larger n_pool, or call reset()")
        return i

    def _dress_slot(self, k: int, i: int, stem: float, stem_dir: np.ndarray) -> None:
        """Make pool slot k look, weigh and collide like leaf i (blade frame at the centre)."""
        m, f, leaf = self.model, self.frames, self.tree.leaves[i]
        blade, blade_col, pet, pet_col = self.pool_geoms[k]
        surgery.copy_geom_shape(m, blade, f.geoms[i, 0])
        surgery.set_geom_pose(m, blade, f.mesh_offset_pos[i], f.mesh_offset_quat[i])
        surgery.set_box(m, blade_col, leaf_mjcf.collision_half_size(leaf))
        m.geom_rgba[blade_col] = leaf_mjcf.COLLISION_RGBA
        surgery.enable_leaf_collisions(m, blade_col)
        base = np.array([-0.5 * leaf.length, 0.0, -leaf_shape.centre_height(leaf.length,
                                                                            leaf.droop)])
        if stem > surgery.MIN_STUB:
            surgery.copy_geom_shape(m, pet, f.geoms[i, 2])
            for g in (pet, pet_col):
                surgery.set_rod(m, g, base - stem * stem_dir, base)
            m.geom_rgba[pet_col] = leaf_mjcf.COLLISION_RGBA
            surgery.enable_leaf_collisions(m, pet_col)
        mass = leaf_mjcf.blade_mass(leaf)
        surgery.set_pool_inertia(m, self.pool_body[k], self._pool_dof[k], mass,
                                 leaf_mjcf.blade_inertia(mass, leaf.length, leaf.width))

    def _leave_stump(self, i: int, stem: float) -> None:
        """Hide leaf i's attached blade; shorten its petiole to what stays on the tree."""
        m, f = self.model, self.frames
        for g in f.geoms[i, :2]:
            if g >= 0:
                surgery.hide_geom(m, g)
        if stem <= 0.0:
            return  # cut through the blade: the whole petiole stays on the tree
        p0, p1 = f.petiole_base_local[i], f.blade_base_local[i]
        stump = float(np.linalg.norm(p1 - p0)) - stem
        for g in f.geoms[i, 2:][f.geoms[i, 2:] >= 0]:
            if stump < surgery.MIN_STUB:
                surgery.hide_geom(m, g)
            else:
                surgery.set_rod(m, g, p0, p0 + stump * (p1 - p0) / np.linalg.norm(p1 - p0))

    def reset(self, data: mujoco.MjData) -> None:
        """Undo every sever: restore the model fields, park the pool bodies, re-attach leaves.

        Leaf hinge angles in data are left as they are (mj_resetData resets those).
        """
        self._snapshot.restore(self.model)
        for qadr, dadr in zip(self._pool_qpos, self._pool_dof, strict=True):
            data.qpos[qadr:qadr + 7] = self.model.qpos0[qadr:qadr + 7]
            data.qvel[dadr:dadr + 6] = 0.0
        self.frames.restore_attached()
        self.slot_of_leaf[:], self.leaf_of_slot[:], self.stem_length[:] = -1, -1, np.nan
        self.leaf_of_geom = self._base_leaf_of_geom.copy()
        mujoco.mj_forward(self.model, data)

