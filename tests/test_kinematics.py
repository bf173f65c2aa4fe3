"""The damped least-squares IK and gravity feed-forward shared by the Adroit and kitchen demonstrators."""

import mujoco
import numpy as np
import pytest

from dtp_course.demonstrators.kinematics import (
    SiteKinematics,
    dls_step,
    dls_step_within_limits,
    limit_norm,
    orientation_error,
)

# A planar two-link arm: hinges about y at the base and the elbow, links of 0.3 m and 0.2 m along x,
# 1 kg at each link's end; the site "tip" is at the second link's end.
TWO_LINK_ARM = """
<mujoco>
  <option gravity="0 0 -9.81"/>
  <worldbody>
    <body name="upper">
      <joint name="shoulder" type="hinge" axis="0 1 0"/>
      <geom type="sphere" size="0.01" pos="0.3 0 0" mass="1"/>
      <body name="lower" pos="0.3 0 0">
        <joint name="elbow" type="hinge" axis="0 1 0"/>
        <geom type="sphere" size="0.01" pos="0.2 0 0" mass="1"/>
        <site name="tip" pos="0.2 0 0"/>
      </body>
    </body>
  </worldbody>
</mujoco>
"""


@pytest.fixture
def arm():
    return SiteKinematics(mujoco.MjModel.from_xml_string(TWO_LINK_ARM))


def test_dls_step_is_the_closed_form_and_the_equivalent_tikhonov_solution():
    rng = np.random.default_rng(0)
    jacobian, error, damping = rng.normal(size=(3, 5)), rng.normal(size=3), 0.3
    dq = dls_step(jacobian, error, damping)
    closed_form = jacobian.T @ np.linalg.solve(jacobian @ jacobian.T + damping**2 * np.eye(3), error)
    tikhonov = np.linalg.solve(jacobian.T @ jacobian + damping**2 * np.eye(5), jacobian.T @ error)
    np.testing.assert_allclose(dq, closed_form, rtol=1e-10, atol=1e-12)
    np.testing.assert_allclose(dq, tikhonov, rtol=1e-10, atol=1e-12)  # argmin |J dq - e|^2 + lambda^2 |dq|^2


def test_dls_step_reduces_the_error_and_solves_it_without_damping():
    rng = np.random.default_rng(1)
    jacobian, error = rng.normal(size=(3, 4)), rng.normal(size=3)
    damped = dls_step(jacobian, error, 0.5)
    assert np.linalg.norm(error - jacobian @ damped) < np.linalg.norm(error)
    assert np.linalg.norm(damped) < np.linalg.norm(dls_step(jacobian, error, 0.0))  # damping shortens the step
    np.testing.assert_allclose(jacobian @ dls_step(jacobian, error, 0.0), error, atol=1e-10)


def test_null_step_moves_the_joints_without_moving_the_task():
    rng = np.random.default_rng(2)
    jacobian, error, null_step = rng.normal(size=(3, 6)), rng.normal(size=3), rng.normal(size=6)
    with_pull = dls_step(jacobian, error, 0.0, null_step=null_step)
    without = dls_step(jacobian, error, 0.0)
    np.testing.assert_allclose(jacobian @ (with_pull - without), 0.0, atol=1e-10)
    assert np.linalg.norm(with_pull - without) > 0.1  # ... but it does move the joints


def test_held_joints_do_not_move_and_the_others_solve_the_reduced_problem():
    rng = np.random.default_rng(3)
    jacobian, error, null_step = rng.normal(size=(3, 5)), rng.normal(size=3), rng.normal(size=5)
    free = np.array([1.0, 0.0, 1.0, 1.0, 0.0])
    dq = dls_step(jacobian, error, 0.1, null_step=null_step, free=free)
    assert np.all(dq[free == 0] == 0.0)
    kept = free > 0
    reduced = dls_step(jacobian[:, kept], error, 0.1, null_step=null_step[kept])
    np.testing.assert_allclose(dq[kept], reduced, atol=1e-12)


def test_a_joint_at_its_limit_is_dropped_and_the_others_take_over():
    jacobian = np.array([[1.0, 0.5, 0.0], [0.0, 1.0, 1.0], [0.0, 0.0, 1.0]])
    error = np.array([0.05, 0.0, 0.0])
    q, low, high = np.zeros(3), np.full(3, -1.0), np.array([0.0, 1.0, 1.0])  # joint 0 sits on its upper limit
    assert dls_step(jacobian, error, 0.05)[0] > 0  # unconstrained, joint 0 would push past it
    dq = dls_step_within_limits(jacobian, error, 0.05, q, low, high, solves=2)
    assert dq[0] == 0.0
    assert np.linalg.norm(error - jacobian @ dq) < np.linalg.norm(error)  # joints 1 and 2 still reduce the error
    np.testing.assert_array_equal(dls_step_within_limits(jacobian, error, 0.05, q, low, high, solves=1),
                                  dls_step(jacobian, error, 0.05))  # one solve: limits not looked at


def test_orientation_error_of_a_small_turn_is_sin_angle_times_axis():
    angle = 0.1
    c, s = np.cos(angle), np.sin(angle)
    about_z = np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])
    np.testing.assert_allclose(orientation_error(np.eye(3), about_z), [0.0, 0.0, s], atol=1e-12)
    np.testing.assert_allclose(orientation_error(about_z, np.eye(3)), [0.0, 0.0, -s], atol=1e-12)


def test_limit_norm_shortens_only_long_vectors():
    short, norm = limit_norm(np.array([0.03, 0.04, 0.0]), 0.1)
    np.testing.assert_array_equal(short, [0.03, 0.04, 0.0])
    long, norm = limit_norm(np.array([3.0, 4.0, 0.0]), 0.1)
    assert norm == 5.0
    np.testing.assert_allclose(long, [0.06, 0.08, 0.0])


def test_site_jacobian_matches_finite_differences(arm):
    q = np.array([0.4, -0.7])
    arm.pose(q)
    jac_pos, jac_rot = arm.site_jacobians(arm.site("tip"))
    numeric = np.empty((3, 2))
    for j in range(2):
        step = np.zeros(2)
        step[j] = 1e-6
        arm.pose(q + step)
        ahead = arm.data.site_xpos[arm.site("tip")].copy()
        arm.pose(q - step)
        numeric[:, j] = (ahead - arm.data.site_xpos[arm.site("tip")]) / 2e-6
    np.testing.assert_allclose(jac_pos, numeric, atol=1e-6)
    np.testing.assert_allclose(jac_rot, [[0.0, 0.0], [1.0, 1.0], [0.0, 0.0]], atol=1e-12)  # both hinges about y


def test_repeated_dls_steps_bring_the_site_to_a_reachable_target(arm):
    tip, target, q = arm.site("tip"), np.array([0.25, 0.0, -0.2]), np.array([0.1, 0.2])
    arm.pose(q)
    start = np.linalg.norm(target - arm.data.site_xpos[tip])
    for _ in range(30):
        arm.pose(q)
        jac_pos, _ = arm.site_jacobians(tip)
        error, _ = limit_norm(target - arm.data.site_xpos[tip], 0.05)
        q = q + dls_step(jac_pos, error, 0.05)
    arm.pose(q)
    assert start > 0.1 and np.linalg.norm(target - arm.data.site_xpos[tip]) < 1e-3


def test_gravity_forces_are_the_torques_that_hold_the_two_masses(arm):
    g, q = 9.81, np.array([0.3, 0.5])
    arm.pose(q)
    forces = arm.gravity_forces()
    # Gravity on 1 kg at horizontal reach x (m) from a hinge about +y has torque (x, 0, z) x (0, 0, -g) = +g x
    # about y (it turns positive q, tip down); holding it takes -g x.
    elbow_reach = 0.2 * np.cos(q[0] + q[1])
    shoulder_reach = 0.3 * np.cos(q[0]) + (0.3 * np.cos(q[0]) + elbow_reach)
    np.testing.assert_allclose(forces, [-g * shoulder_reach, -g * elbow_reach], rtol=1e-9)
