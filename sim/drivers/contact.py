"""The arm's contact monitor in the twin: the external joint torques and the force at the tool.

The j2n6s300 has a torque sensor in every joint; its driver tells a collision from the joints'
torques beyond the arm's own model. The twin reads that external torque from the physics: the
arm joints' share of the contact forces, J_c^T f_c over every contact (the tool's own parts
touching each other cancel, the wheels on the ground do not reach the arm). The force at the
tool is estimated from it as a driver would: the wrench at the opening that explains those
torques, w = J^-T tau with J the opening's (6, 6) Jacobian (least squares near a singularity,
`ToolWrench`);
its force part is the net contact force wherever on the tool the contacts are (for contacts on
the arm's own links it is the equivalent force at the opening). A motion stops when that force
passes `DriverConfig.contact_force`, or a joint's external torque passes its torque limit
(40, 80, 40, 20, 20, 20 N m, the arm asset's).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import mujoco
import numpy as np
from scipy.linalg.lapack import dgesv

from control.interfaces import ARM_CONTACT

CONTACT_ROWS = (int(mujoco.mjtConstraint.mjCNSTR_CONTACT_FRICTIONLESS),
                int(mujoco.mjtConstraint.mjCNSTR_CONTACT_PYRAMIDAL),
                int(mujoco.mjtConstraint.mjCNSTR_CONTACT_ELLIPTIC))
# (constraint type,) True for the contact rows: a lookup instead of a search each step.
_IS_CONTACT_ROW = np.isin(np.arange(max(CONTACT_ROWS) + 1), CONTACT_ROWS)
SINGULAR_RCOND = 1e-6  # singular values below this share of the largest are dropped [-]


@dataclass(frozen=True)
class ContactReading:
    """What the monitor read at one step.

    Attributes:
        torques: (6,) external torque on each arm joint [N m].
        force: (3,) the estimated force at the tool's opening, world frame [N].
    """

    torques: np.ndarray
    force: np.ndarray

    @property
    def magnitude(self) -> float:
        """The estimated force's magnitude [N]."""
        return math.sqrt(float(self.force @ self.force))  # np.linalg.norm's own sum


class ContactMonitor:
    """Reads the arm's external torques and tells when a contact passes the thresholds.

    Attributes:
        force_limit: the largest accepted force at the tool [N].
        torque_limits: (6,) the largest accepted external torque on each joint [N m].
    """

    def __init__(self, model: mujoco.MjModel, dofs: np.ndarray, site: str,
                 force_limit: float, torque_limits: np.ndarray) -> None:
        """Binds to the arm's degrees of freedom and the tool's opening site.

        Args:
            model: the compiled twin.
            dofs: (6,) the arm joints' dof addresses.
            site: the opening's site name.
            force_limit: [N].
            torque_limits: (6,) [N m].
        """
        if not force_limit > 0:
            raise ValueError(f"the contact force limit must be > 0 N, got {force_limit}")
        self.model, self.dofs = model, np.asarray(dofs, dtype=int)
        self.site = model.site(site).id
        self.force_limit = float(force_limit)
        self.torque_limits = np.asarray(torque_limits, dtype=float)
        self._jac = np.zeros((6, model.nv))  # translation rows, then rotation rows
        self._qfrc = np.zeros(model.nv)
        self._arm_geom = _subtree_geoms(model, int(model.dof_bodyid[self.dofs[0]]))
        self._wrench = ToolWrench()

    def read(self, data: mujoco.MjData) -> ContactReading:
        """The external torques and the tool force of the contacts of the last step."""
        ncon = data.ncon
        if ncon == 0 or not self._arm_geom[data.contact.geom[:ncon]].any():
            return ContactReading(np.zeros(len(self.dofs)), np.zeros(3))
        nefc = data.nefc
        rows = _IS_CONTACT_ROW[data.efc_type[:nefc]]
        mujoco.mj_mulJacTVec(self.model, data, self._qfrc, np.where(rows, data.efc_force[:nefc],
                                                                     0.0))
        torques = self._qfrc[self.dofs]
        jac = self._jac
        mujoco.mj_jacSite(self.model, data, jac[:3], jac[3:], self.site)
        return ContactReading(torques, self._wrench(jac[:, self.dofs], torques)[:3])

    def fault(self, reading: ContactReading, start: ContactReading | None = None) -> str:
        """Why `reading` is a contact the arm must stop for ('' when it is not).

        Args:
            reading: the contact now.
            start: the contact when the motion began: a motion that starts in contact (a
                retreat after a stop) may go on as long as it presses no harder than that.
        """
        force_limit, torque_limits = self.force_limit, self.torque_limits
        if start is not None:
            force_limit = max(force_limit, start.magnitude)
            torque_limits = np.maximum(torque_limits, np.abs(start.torques))
        if reading.magnitude > force_limit:
            return (f"{ARM_CONTACT}: {reading.magnitude:.1f} N at the tool "
                    f"(limit {force_limit:.1f} N)")
        over = np.abs(reading.torques) > torque_limits
        if over.any():
            j = int(np.argmax(np.abs(reading.torques) - torque_limits))
            return (f"{ARM_CONTACT}: {abs(reading.torques[j]):.1f} N m external torque on joint "
                    f"{j + 1} (limit {torque_limits[j]:.1f} N m)")
        return ""


class ToolWrench:
    """The wrench w at a site whose joint torques are tau: J^T w = tau, J the (6, 6) Jacobian.

    Near a singularity (a singular value of J at most SINGULAR_RCOND of the largest) the least-
    squares solution with those singular values dropped, elsewhere the exact one, which is the
    same solution. Which case holds comes from J's singular values at a reference Jacobian,
    bounded at the next ones by Weyl's inequality (a singular value moves by at most the
    Frobenius norm of the change), so the singular values are computed again only when the
    Jacobian has moved far enough from the reference that the bound cannot tell.
    """

    def __init__(self) -> None:
        self._reference: tuple[np.ndarray, float, float] | None = None  # J, s_min, s_max

    def __call__(self, J: np.ndarray, torques: np.ndarray) -> np.ndarray:
        """(6,) the wrench [N, N m] of the site with Jacobian J (6, 6) under torques (6,) [N m].

        J: translation rows, then rotation rows.
        """
        reference = self._reference
        if reference is not None:
            change = J - reference[0]
            bound = math.sqrt(float(np.vdot(change, change)))
            if reference[1] - bound > SINGULAR_RCOND * (reference[2] + bound):
                return _solve(J.T, torques)
        s = np.linalg.svd(J, compute_uv=False)
        self._reference = (J.copy(), float(s[-1]), float(s[0]))
        if s[-1] > SINGULAR_RCOND * s[0]:
            return _solve(J.T, torques)
        return np.linalg.lstsq(J.T, torques, rcond=SINGULAR_RCOND)[0]


def _solve(A: np.ndarray, b: np.ndarray) -> np.ndarray:
    """The solution of A x = b for a regular (n, n) A: LAPACK's LU solve (np.linalg.solve's).

    Called directly it costs a few microseconds less; the monitor solves once a physics step.
    """
    _, _, x, info = dgesv(A, b)
    if info != 0:
        raise np.linalg.LinAlgError(f"singular matrix (LAPACK dgesv info {info})")
    return x


def _subtree_geoms(model: mujoco.MjModel, root: int) -> np.ndarray:
    """(ngeom,) True for the geoms of body `root` and every body below it."""
    inside = np.zeros(model.nbody, dtype=bool)
    for body in range(model.nbody):  # parents come before their children
        inside[body] = body == root or (body > 0 and inside[model.body_parentid[body]])
    return inside[model.geom_bodyid]
