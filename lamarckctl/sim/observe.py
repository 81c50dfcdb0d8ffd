"""What the controller sees: the body state read from qpos and qvel (SPEC §3).

Inputs, in order: the core's orientation as Euler angles (roll, pitch, yaw) from the free
joint's quaternion; the core's linear velocity (3, world frame, the free joint's ``qvel[0:3]``);
its angular velocity (3, core frame, ``qvel[3:6]`` as MuJoCo defines a free joint's); each hinge's
angle in BFS order; and, with joint-velocity inputs, each hinge's velocity in BFS order.

The Euler angles are the aerospace (z-y-x) convention: the core's orientation is
``Rz(yaw) · Ry(pitch) · Rx(roll)``, with pitch in [−π/2, π/2].
"""

from __future__ import annotations

import numpy as np

from lamarckctl.brain.layout import N_BODY_INPUTS
from lamarckctl.sim.model import CompiledBody

__all__ = ["euler_from_quat", "Observer"]


def euler_from_quat(quat: np.ndarray) -> np.ndarray:
    """Roll, pitch, yaw (k, 3) in radians of unit quaternions (k, 4) in MuJoCo's (w, x, y, z)."""
    w, x, y, z = quat[:, 0], quat[:, 1], quat[:, 2], quat[:, 3]
    out = np.empty((quat.shape[0], 3))
    out[:, 0] = np.arctan2(2.0 * (w * x + y * z), 1.0 - 2.0 * (x * x + y * y))
    out[:, 1] = np.arcsin(np.clip(2.0 * (w * y - z * x), -1.0, 1.0))
    out[:, 2] = np.arctan2(2.0 * (w * z + x * y), 1.0 - 2.0 * (y * y + z * z))
    return out


class Observer:
    """Fills the controller inputs of k simulations from their qpos and qvel rows.

    Args:
        compiled: the compiled body (its qpos/qvel addresses).
        joint_velocity_inputs: append hinge velocities after the hinge angles.
    """

    __slots__ = ("_qa", "_va", "_hq", "_hv", "_h", "n_inputs", "_velocities")

    def __init__(self, compiled: CompiledBody, joint_velocity_inputs: bool = False) -> None:
        self._qa = compiled.core_qpos_adr
        self._va = compiled.core_qvel_adr
        self._hq = compiled.hinge_qpos_adr
        self._hv = compiled.hinge_qvel_adr
        self._h = compiled.n_hinges
        self._velocities = joint_velocity_inputs
        self.n_inputs = N_BODY_INPUTS + (2 if joint_velocity_inputs else 1) * self._h

    def __call__(self, qpos: np.ndarray, qvel: np.ndarray) -> np.ndarray:
        """Inputs (k, n_in) for qpos (k, nq) and qvel (k, nv)."""
        k = qpos.shape[0]
        x = np.empty((k, self.n_inputs))
        x[:, 0:3] = euler_from_quat(qpos[:, self._qa + 3 : self._qa + 7])
        x[:, 3:9] = qvel[:, self._va : self._va + 6]
        h0 = N_BODY_INPUTS
        x[:, h0 : h0 + self._h] = qpos[:, self._hq]
        if self._velocities:
            x[:, h0 + self._h :] = qvel[:, self._hv]
        return x
