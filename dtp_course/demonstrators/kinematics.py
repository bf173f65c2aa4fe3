"""Inverse kinematics shared by the MuJoCo demonstrators (Adroit, Franka Kitchen).

Both scripted controllers keep a private copy of their env's MuJoCo model,
pose it at the observed joint angles and take one damped least-squares (DLS)
step per env step on a site's Jacobian:

    dq = J^T (J J^T + lambda^2 I)^-1 e  +  (I - J^T (J J^T + lambda^2 I)^-1 J) dq_null

``e`` is the task-space error (position in m, optionally stacked with a
weighted orientation error in rad), ``lambda`` the damping (keeps the step
bounded near singular poses) and ``dq_null`` a joint-space step that acts
only in the Jacobian's null space (a pull towards a rest posture). Joints at
a limit that the step would push further are dropped and the step solved
again (:func:`dls_step_within_limits`).

Both robots hold their joints with position servos that only push when they
lag their target, so the controllers also add gravity feed-forward: the joint
forces that hold the pose still, from ``mujoco.mj_rne`` at zero velocity
(:meth:`SiteKinematics.gravity_forces`).
"""

import mujoco
import numpy as np

__all__ = ["dls_step", "dls_step_within_limits", "orientation_error", "limit_norm", "SiteKinematics"]


def dls_step(jacobian, error, damping, null_step=None, free=None):
    """One damped least-squares joint step (rad or m, shape (n,)).

    Parameters
    ----------
    jacobian : ndarray of shape (m, n)
        Task-space rows (m: 3 for a position, 6 with an orientation) by joint columns.
    error : ndarray of shape (m,)
        Task-space error to remove (m, or weighted rad for orientation rows).
    damping : float
        ``lambda`` of ``J^T (J J^T + lambda^2 I)^-1``; 0 gives the plain pseudo-inverse
        (for a full-row-rank ``J``).
    null_step : ndarray of shape (n,), optional
        Joint step projected into the Jacobian's null space and added.
    free : ndarray of shape (n,), optional
        1 for joints the step may move, 0 for joints held still (their columns are
        zeroed and they get no null-space motion). Default: every joint free.

    Returns
    -------
    ndarray of shape (n,)
        ``J^T (J J^T + lambda^2 I)^-1 e + (I - J^T (J J^T + lambda^2 I)^-1 J) null_step``,
        with ``J`` and ``I`` restricted to the free joints.
    """
    if free is not None:
        jacobian = jacobian * free
    inverse = jacobian.T @ np.linalg.inv(jacobian @ jacobian.T + damping**2 * np.eye(len(error)))
    dq = inverse @ error
    if null_step is not None:
        identity = np.eye(jacobian.shape[1]) if free is None else np.diag(free)
        dq = dq + (identity - inverse @ jacobian) @ null_step
    return dq


def dls_step_within_limits(jacobian, error, damping, q, low, high, null_step=None, solves=2, margin=1e-3):
    """A damped least-squares step (shape (n,)) that does not push joints past their limits.

    Solves :func:`dls_step`; joints within ``margin`` of a limit that the step
    would move further out are then held still and the step is solved again,
    at most ``solves`` times in all. The step is not clipped: the caller clips
    the joint targets.

    Parameters
    ----------
    jacobian : ndarray of shape (m, n)
    error : ndarray of shape (m,)
    damping : float
    q : ndarray of shape (n,)
        Joint positions now (rad or m).
    low, high : ndarray of shape (n,)
        Joint limits (rad or m).
    null_step : ndarray of shape (n,), optional
        See :func:`dls_step`.
    solves : int
        Most solves (1: limits are not looked at).
    margin : float
        How near a limit (rad or m) counts as at it.

    Returns
    -------
    ndarray of shape (n,), the joint step of the last solve.
    """
    free = np.ones(len(q))
    for _ in range(solves):
        dq = dls_step(jacobian, error, damping, null_step, free)
        stuck = ((q <= low + margin) & (dq < 0)) | ((q >= high - margin) & (dq > 0))
        if not (stuck & (free > 0)).any():
            break
        free[stuck] = 0.0
    return dq


def orientation_error(axes, target_axes):
    """Small rotation (rad, shape (3,), world frame) that turns ``axes`` towards ``target_axes``.

    ``0.5 * sum_i axes[:, i] x target_axes[:, i]`` for 3 x 3 rotation matrices
    whose columns are a frame's axes in the world: for a small turn by angle
    ``t`` about unit axis ``u`` it is ``sin(t) u``.
    """
    return 0.5 * sum(np.cross(axes[:, i], target_axes[:, i]) for i in range(3))


def limit_norm(vector, max_norm):
    """``vector`` scaled down to length ``max_norm`` if longer, and its length before.

    Returns
    -------
    (ndarray of the shape of ``vector``, float)
    """
    norm = np.linalg.norm(vector)
    if norm > max_norm:
        vector = vector * (max_norm / norm)
    return vector, norm


class SiteKinematics:
    """A private MuJoCo model and data: pose them, then read site Jacobians and gravity forces.

    Parameters
    ----------
    model : mujoco.MjModel
        The env's model (only read; this object keeps its own ``MjData``).
    """

    def __init__(self, model):
        self.model = model
        self.data = mujoco.MjData(model)

    def site(self, name):
        """Index of site ``name`` in the model."""
        return mujoco.mj_name2id(self.model, mujoco.mjtObj.mjOBJ_SITE, name)

    def pose(self, qpos):
        """Set the first ``len(qpos)`` joint positions (rad or m) and update the kinematics the Jacobians need."""
        self.data.qpos[:len(qpos)] = qpos
        mujoco.mj_kinematics(self.model, self.data)
        mujoco.mj_comPos(self.model, self.data)  # the Jacobians need cdof

    def site_jacobians(self, site):
        """Position and rotation Jacobians of site index ``site`` at the current pose.

        Returns
        -------
        (ndarray of shape (3, nv), ndarray of shape (3, nv)): m and rad per unit of each dof.
        """
        jac_pos = np.zeros((3, self.model.nv))
        jac_rot = np.zeros((3, self.model.nv))
        mujoco.mj_jacSite(self.model, self.data, jac_pos, jac_rot, site)
        return jac_pos, jac_rot

    def gravity_forces(self):
        """Joint forces (N or N m, shape (nv,)) that hold the current pose still against gravity.

        ``mujoco.mj_rne`` at zero velocity and acceleration: the bias forces are gravity alone.
        """
        self.data.qvel[:] = 0.0
        forces = np.zeros(self.model.nv)
        mujoco.mj_rne(self.model, self.data, 0, forces)
        return forces
