"""Contact impulses during an attempt: robot on each leaf, leaf on leaf, robot on wood.

Each physics step the normal forces of the contacts that involve a leaf or the wood are
multiplied by the step and summed per leaf, so the record says how hard the tool pushed the
target and its neighbours, how hard neighbours pushed the target, and whether the tool ran
into a branch. A contact's normal force is the sum of its pyramid's constraint forces (what
`mj_contactForce` returns, read at once for the contacts of leaves and wood). Beside the impulses the ledger keeps
the largest contact force on the robot from wood and leaves: the magnitude of the net force
(normal and friction) of those contacts at one step, what the arm's joint torque sensors feel
(a twig pinched between two gates pushes both ways and nets out).
"""

from __future__ import annotations

import math

import mujoco
import numpy as np

from control.robot import collision
from sim.leaves import LeafRegistry
from sim.world import World


# Bits of a geom's class in the ledger's lookup table.
_ROBOT, _WOOD, _TOOL, _LEAF = 1, 2, 4, 8
_PYRAMID = np.arange(4)
# A pyramid's four forces (f_0, f_1, f_2, f_3) to (normal, tangent 1, tangent 2) before the
# tangents are scaled by their friction coefficients: (sum, f_0 - f_1, f_2 - f_3).
_DECODE = np.array([[1.0, 1.0, 0.0], [1.0, -1.0, 0.0], [1.0, 0.0, 1.0], [1.0, 0.0, -1.0]])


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
        self._robot = (m.geom_contype & collision.ROBOT_CONTYPE) > 0
        self._wood = m.geom_contype == collision.WOOD_CONTYPE
        self._tool = np.zeros(m.ngeom, dtype=bool)
        self._tool[tool_geoms] = True
        # Each geom's class as bits, so one lookup classifies a step's contacts.
        self._fixed_code = (_ROBOT * self._robot + _WOOD * self._wood
                            + _TOOL * self._tool).astype(np.int32)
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
            self._code = self._fixed_code + _LEAF * (self.leaves.leaf_of_geom >= 0)
            self._version = self.leaves.version
        geoms = data.contact.geom[:ncon]
        code = self._code[geoms]
        either = code[:, 0] | code[:, 1]
        index = np.flatnonzero(either & (_WOOD | _LEAF))
        if not len(index):  # the wheels on the ground, the tool's own parts
            self._felt(0.0)
            return
        self._book(world, index, geoms[index], code[index], either[index])

    def _book(self, world: World, index: np.ndarray, geoms: np.ndarray, code: np.ndarray,
              either: np.ndarray) -> None:
        """Books the contacts `index` that involve wood or a leaf (their geoms and classes)."""
        local = self.local_forces(index)
        impulse = np.abs(local[:, 0]) * world.timestep
        robot = (either & _ROBOT) > 0
        on_wood = robot & ((either & _WOOD) > 0)
        if on_wood.any():
            self.robot_on_wood += float(impulse[on_wood].sum())
        felt = robot & ((code[:, 0] & code[:, 1] & _ROBOT) == 0)  # robot on the other geom
        if felt.any():
            force = self.contact_forces(index[felt], local[felt])
            sign = np.where(code[felt, 1] & _ROBOT, 1.0, -1.0)  # the robot's geom is second
            net = sign @ force  # (3,) on the robot
            self._felt(math.sqrt(float(net @ net)))
        else:
            self._felt(0.0)
        leafy = (either & _LEAF) > 0
        if not leafy.any():
            return
        owner = self.leaves.leaf_of_geom[geoms]
        pair = ((code[:, 0] & code[:, 1] & _LEAF) > 0) & (owner[:, 0] != owner[:, 1])
        if pair.any():
            np.add.at(self.leaf_on_leaf, owner[pair].ravel(), np.repeat(impulse[pair], 2))
        touch = robot & leafy
        if touch.any():
            leaf = owner[touch].max(axis=1)
            np.add.at(self.robot_on_leaf, leaf, impulse[touch])
            tool = (either[touch] & _TOOL) > 0
            np.add.at(self.tool_on_leaf, leaf[tool], impulse[touch][tool])
