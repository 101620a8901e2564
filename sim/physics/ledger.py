"""Contact impulses during an attempt: robot on each leaf, leaf on leaf, robot on wood.

Each physics step the normal forces of the contacts that involve a leaf or the wood are
multiplied by the step and summed per leaf, so the record says how hard the tool pushed the
target and its neighbours, how hard neighbours pushed the target, and whether the tool ran
into a branch. A contact's normal force is the sum of its pyramid's constraint forces (what
`mj_contactForce` returns, read at once for the contacts of leaves and wood). Beside the
impulses the ledger keeps the largest contact force on the robot from wood and leaves: the
magnitude of the net force (normal and friction) of those contacts at one step, what the arm's
joint torque sensors feel (a twig pinched between two gates pushes both ways and nets out).
Which contacts count for what is looked up per pair of geom classes (`pair_flags`), so a
step's bookkeeping is a few array operations whatever the number of contacts.
"""

from __future__ import annotations

import math

import mujoco
import numpy as np

from control.robot import collision
from sim.leaves import LeafRegistry
from sim.world import World

# A geom's class, as bits: the robot's, the wood's, the end-effector's own, a leaf's.
_ROBOT, _WOOD, _TOOL, _LEAF = 1, 2, 4, 8
_PAIR_KEY = np.array([16, 1], dtype=np.int32)  # a contact's classes (a, b) -> a * 16 + b
_PYRAMID = np.arange(4)
# A pyramid's four forces (f_0, f_1, f_2, f_3) to (normal, tangent 1, tangent 2) before the
# tangents are scaled by their friction coefficients: (sum, f_0 - f_1, f_2 - f_3).
_DECODE = np.array([[1.0, 1.0, 0.0], [1.0, -1.0, 0.0], [1.0, 0.0, 1.0], [1.0, 0.0, -1.0]])
# How a contact is booked, as bit numbers of its flags: robot on wood; felt by the robot (the
# robot on one side only, wood or a leaf on the other); the robot's geom the second of the
# two; leaf on leaf; robot on a leaf; the end-effector's own geom on a leaf.
_BY_WOOD, _BY_FELT, _BY_SECOND, _BY_PAIR, _BY_TOUCH, _BY_TOOL = range(6)


def pair_flags() -> np.ndarray:
    """(256,) the booking flags of a contact of geom classes a, b at a * 16 + b (0: none)."""
    flags = np.zeros(256, dtype=np.uint8)
    for a in range(16):
        for b in range(16):
            either, both = a | b, a & b
            robot, leafy = bool(either & _ROBOT), bool(either & _LEAF)
            felt = robot and not both & _ROBOT and bool(either & (_WOOD | _LEAF))
            touch = robot and leafy
            flags[a * 16 + b] = ((robot and bool(either & _WOOD)) << _BY_WOOD
                                 | felt << _BY_FELT | (felt and bool(b & _ROBOT)) << _BY_SECOND
                                 | bool(both & _LEAF) << _BY_PAIR | touch << _BY_TOUCH
                                 | (touch and bool(either & _TOOL)) << _BY_TOOL)
    return flags


_PAIR_FLAGS = pair_flags()


class ContactLedger:
    """Sums contact impulses [N s] while `recording`.

    Attributes:
        robot_on_leaf: (N,) impulse of robot geoms on each leaf.
        leaf_on_leaf: (N,) impulse of other leaves on each leaf.
        tool_on_leaf: (N,) impulse of the end-effector's own geoms on each leaf.
        robot_on_wood: impulse of the robot on trunk, branches and pot.
        max_force: the largest net contact force of wood and leaves on the robot [N].
        max_force_step: the largest increase of that force within one physics step [N] (the
            most an arm's contact monitor, checking after every step, can overshoot by).
    """

    def __init__(self, world: World, leaves: LeafRegistry, tool_geoms: np.ndarray) -> None:
        self.world, self.leaves = world, leaves
        m = world.model
        robot = (m.geom_contype & collision.ROBOT_CONTYPE) > 0
        wood = m.geom_contype == collision.WOOD_CONTYPE
        tool = np.zeros(m.ngeom, dtype=bool)
        tool[tool_geoms] = True
        # Each geom's class as bits, so two lookups classify a step's contacts.
        self._fixed_code = (_ROBOT * robot + _WOOD * wood + _TOOL * tool).astype(np.int32)
        self._code = self._fixed_code
        self.recording = False
        self._version = -1
        self.clear()
        world.add_hook(after=self._after, on_reset=self.clear)

    def clear(self) -> None:
        """Forgets every impulse."""
        n = self.leaves.n_leaves
        self.robot_on_leaf, self.leaf_on_leaf = np.zeros(n), np.zeros(n)
        self.tool_on_leaf = np.zeros(n)
        self.robot_on_wood, self.max_force, self.max_force_step = 0.0, 0.0, 0.0
        self._force = 0.0

    def normal_forces(self, index: np.ndarray | None = None) -> np.ndarray:
        """Normal force of contacts `index` (default every contact) now [N] (0 without force)."""
        if index is None:
            index = np.arange(self.world.data.ncon)
        return self.local_forces(index)[:, 0]

    def local_forces(self, index: np.ndarray) -> np.ndarray:
        """(k, 3) force of contacts `index` in their contact frames [N]: normal, two tangents.

        MuJoCo's pyramid forces decode as normal = their sum, tangent i = (f_2i - f_2i+1) x
        friction_i; an elliptic cone's are the components themselves; a contact without force
        (excluded) has none.
        """
        data = self.world.data
        con, force = data.contact, data.efc_force
        model = self.world.model
        adr = con.efc_address[index]
        if model.opt.cone == 0 and len(adr) and adr.min() >= 0 and (con.dim[index] == 3).all():
            local = force[adr[:, None] + _PYRAMID] @ _DECODE  # the usual case: one pass
            local[:, 1:] *= con.friction[index, :2]
            return local
        dim = con.dim[index]
        local = np.zeros((len(index), 3))
        one, three = (adr >= 0) & (dim == 1), (adr >= 0) & (dim == 3)
        local[one, 0] = force[adr[one]]
        if model.opt.cone == 0:
            local[three] = force[adr[three, None] + _PYRAMID] @ _DECODE
            local[three, 1:] *= con.friction[index[three], :2]
        else:
            local[three] = force[adr[three, None] + np.arange(3)]
        for k in np.flatnonzero((adr >= 0) & ~one & ~three):  # torsional or rolling friction
            full = np.zeros(6)
            mujoco.mj_contactForce(model, data, int(index[k]), full)
            local[k] = full[:3]
        return local

    def contact_forces(self, index: np.ndarray, local: np.ndarray | None = None) -> np.ndarray:
        """(k, 3) world force of contacts `index` on their second geom [N] (normal + friction).

        The contact frame's normal points from the first geom to the second. `local`: the
        contacts' `local_forces` when already read.
        """
        if local is None:
            local = self.local_forces(index)
        frame = self.world.data.contact.frame[index].reshape(-1, 3, 3)
        return np.einsum("ki,kij->kj", local, frame)

    def _felt(self, force: float) -> None:
        """Keeps the largest net force on the robot and its largest rise in one step."""
        if force > self.max_force:
            self.max_force = force
        if force - self._force > self.max_force_step:
            self.max_force_step = force - self._force
        self._force = force

    def _after(self, world: World) -> None:
        if not self.recording:
            return
        data = world.data
        ncon = data.ncon
        if ncon == 0:
            self._felt(0.0)
            return
        if self._version != self.leaves.version:  # which geoms carry leaves changed
            self._code = self._fixed_code + np.int32(_LEAF) * (self.leaves.leaf_of_geom >= 0)
            self._version = self.leaves.version
        geoms = data.contact.geom[:ncon]
        flags = _PAIR_FLAGS[self._code[geoms] @ _PAIR_KEY]
        index = flags.nonzero()[0]
        if not len(index):  # the wheels on the ground, the tool's own parts
            self._felt(0.0)
            return
        # (k, 8) each contact's flags as columns of booleans
        bits = np.unpackbits(flags[index, None], axis=1, bitorder="little").view(bool)
        self._book(world, index, geoms[index], bits)

    def _book(self, world: World, index: np.ndarray, geoms: np.ndarray,
              bits: np.ndarray) -> None:
        """Books the contacts `index` that involve wood or a leaf (their geoms and flags)."""
        local = self.local_forces(index)
        impulse = np.abs(local[:, 0]) * world.timestep
        any_of = np.asarray(bits.any(axis=0))  # (8,) which flags any contact has
        if any_of[_BY_WOOD]:
            self.robot_on_wood += float(impulse[bits[:, _BY_WOOD]].sum())
        if any_of[_BY_FELT]:
            felt = bits[:, _BY_FELT]
            sign = np.where(bits[felt, _BY_SECOND], 1.0, -1.0)  # +1: the robot's geom is second
            frame = world.data.contact.frame[index[felt]].reshape(-1, 3, 3)
            net = np.einsum("k,ki,kij->j", sign, local[felt], frame)  # (3,) on the robot
            self._felt(math.sqrt(float(net @ net)))
        else:
            self._felt(0.0)
        if not (any_of[_BY_PAIR] or any_of[_BY_TOUCH]):
            return
        owner = self.leaves.leaf_of_geom[geoms]
        if any_of[_BY_PAIR]:
            pair = bits[:, _BY_PAIR] & (owner[:, 0] != owner[:, 1])
            if pair.any():
                np.add.at(self.leaf_on_leaf, owner[pair].ravel(), np.repeat(impulse[pair], 2))
        if any_of[_BY_TOUCH]:
            touch = bits[:, _BY_TOUCH]
            leaf: np.ndarray = owner[touch].max(axis=1)
            pushed = impulse[touch]
            np.add.at(self.robot_on_leaf, leaf, pushed)
            if any_of[_BY_TOOL]:
                tool = bits[touch, _BY_TOOL]
                np.add.at(self.tool_on_leaf, leaf[tool], pushed[tool])
