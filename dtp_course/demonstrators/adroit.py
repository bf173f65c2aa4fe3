"""Scripted demonstrators for the Adroit hand (door, hammer, relocate, pen).

Adroit's 24-joint hand sits on a small arm; every actuator is a position
servo, and the env maps an action in [-1, 1] to the servo's control range.
So a scripted controller decides *where the joints should be* and converts
those joint targets to actions (:meth:`HandKinematics.to_action`).

* The **arm** (door: 4 base joints, relocate: 6, hammer: 2, pen: none) moves
  the palm with damped least-squares inverse kinematics: MuJoCo's Jacobian of
  the palm site ``S_grasp`` (``mujoco.mj_jacSite``) on a private copy of the
  model, set to the joint angles read from the observation. The hammer's
  inverse kinematics steers the hammer's face instead (``mujoco.mj_jac`` on
  that point, held to the palm body). The solver is shared with the kitchen
  controllers (:mod:`.kinematics`).
* The **fingers** follow grasp primitives: open, or closed around an object.

Measured (50 seeded episodes, ``results/adroit_demonstrators.csv``): hammer
50/50, relocate 48/50, door 48/50 (it goes round the door and pushes it open
from inside), pen 0/50.

Each demonstrator reads only its observation (everything it needs, the
handle, the hammer, the nail, the ball, is in there) plus a few numbers it
keeps from earlier steps of the episode, so it is an ordinary
``action = demonstrator(observation)`` callable with ``start_episode(rng)``.

The tasks' env ids, episode lengths and success rule (``TASKS``,
``PEN_ENV_ID``, :func:`episode_success`) are :mod:`dtp_course.envs.adroit`;
they are also importable from here.
"""

import enum

import gymnasium as gym
import mujoco
import numpy as np

from ..envs.adroit import PEN_ENV_ID, TASKS, episode_success  # noqa: F401  (kept importable from here)
from .kinematics import SiteKinematics, dls_step, dls_step_within_limits, limit_norm, orientation_error

__all__ = ["HandKinematics", "AdroitDemonstrator", "DoorDemonstrator", "RelocateDemonstrator",
           "HammerDemonstrator", "PenDemonstrator", "DoorPhase", "RelocatePhase", "HammerPhase", "PenPhase",
           "DEMONSTRATORS", "TASKS", "episode_success", "measure_demonstrator"]

FINGERS = ("FF", "MF", "RF", "LF")


class HandKinematics(SiteKinematics):
    """A private copy of an Adroit model for Jacobians and action scaling.

    Parameters
    ----------
    env_id : str
        ``AdroitHand{Door,Hammer,Relocate,Pen}-v1``.
    arm_joints : tuple of str
        The joints inverse kinematics may move (arm and, optionally, wrist).
    """

    def __init__(self, env_id, arm_joints):
        env = gym.make(env_id)
        super().__init__(env.unwrapped.model)
        self.act_mean = env.unwrapped.act_mean.copy()
        self.act_rng = env.unwrapped.act_rng.copy()
        env.close()
        self.palm_site = self.site("S_grasp")
        self.joint_names = [mujoco.mj_id2name(self.model, mujoco.mjtObj.mjOBJ_JOINT, j)
                            for j in range(self.model.njnt)]
        # Actuator i drives joint i on every Adroit model (trnid), so joint targets are controls.
        self.n_actuators = self.model.nu
        self.arm = np.array([self.joint_names.index(name) for name in arm_joints])
        # Servo force = gain * ctrl + bias * q: it rests where q = -gain / bias * ctrl
        # (fingers 1:1, but the arm servos settle at 2.5 x their control).
        self.ctrl_per_rad = -self.model.actuator_biasprm[:, 1] / self.model.actuator_gainprm[:, 0]
        self.q_low = self.model.actuator_ctrlrange[:, 0] / self.ctrl_per_rad
        self.q_high = self.model.actuator_ctrlrange[:, 1] / self.ctrl_per_rad
        self.q_low = np.maximum(self.q_low, self.model.jnt_range[:self.n_actuators, 0])
        self.q_high = np.minimum(self.q_high, self.model.jnt_range[:self.n_actuators, 1])

    def joint(self, name):
        """Index of joint ``name`` in qpos (= its actuator's index)."""
        return self.joint_names.index(name)

    def palm(self, qpos_robot):
        """Palm position (m, world frame) of the robot joints ``qpos_robot`` (shape (nu,))."""
        self.pose(qpos_robot)
        return self.data.site_xpos[self.palm_site].copy()

    def ik_step(self, qpos_robot, palm_now, palm_target, memory, palm_axes=None, turn_weight=0.3,
                damping=0.05, max_step=0.05, gain=2.5, integral_gain=0.05, damping_gain=3.0, rest_gain=0.02,
                integral_zone=0.06, limits=None):
        """Arm joint targets that move the palm from ``palm_now`` towards ``palm_target``.

        Damped least squares on the palm site's Jacobian ``J`` (arm joints),
        ``dq = J^T (J J^T + damping^2 I)^-1 e`` (:func:`~.kinematics.dls_step_within_limits`):
        ``e`` is the position error ``palm_target - palm_now`` (m, at most
        ``max_step``) and, if ``palm_axes`` (3 x 3 rotation matrix) is given,
        the orientation error towards it (rad, weighted by ``turn_weight``); a
        small pull of the arm towards 0 acts in the Jacobian's null space. The
        servo target is the PID law of :func:`servo_targets` (``memory`` keeps
        its state); its bias integrates only while the palm is within
        ``integral_zone`` (m) of its target. ``limits`` (low, high), if given,
        replaces the joint limits the targets are clipped to (the joints at a
        limit are still dropped).

        Returns
        -------
        ndarray of shape (len(arm_joints),), arm joint targets (rad or m).
        """
        self.palm(qpos_robot)
        jac_pos, jac_rot = self.site_jacobians(self.palm_site)
        error, norm = limit_norm(np.asarray(palm_target, dtype=float) - np.asarray(palm_now), max_step)
        jac = jac_pos[:, self.arm]
        if palm_axes is not None:
            turn = orientation_error(self.data.site_xmat[self.palm_site].reshape(3, 3), palm_axes)
            error = np.concatenate([error, turn_weight * np.clip(turn, -0.2, 0.2)])
            jac = np.vstack([jac, turn_weight * jac_rot[:, self.arm]])
        q = qpos_robot[self.arm]
        low, high = self.q_low[self.arm], self.q_high[self.arm]
        dq = dls_step_within_limits(jac, error, damping, q, low, high, null_step=rest_gain * -q, solves=2)
        if limits is not None:
            low, high = limits
        near = norm < integral_zone  # integrate only near the target: no wind-up on long moves
        return servo_targets(q, dq, memory, gain, near * integral_gain, damping_gain, low, high)

    def palm_axes(self, qpos_robot):
        """Palm site orientation (3 x 3, columns = site axes in the world) at ``qpos_robot``."""
        self.palm(qpos_robot)
        return self.data.site_xmat[self.palm_site].reshape(3, 3).copy()

    def gravity(self, qpos_robot):
        """Joint forces that hold the robot still against gravity at ``qpos_robot`` (N or N m, shape (nu,)).

        The arm carries the whole hand: its vertical slide needs about 48 N,
        which would sag the servo (stiffness 200 N/m) by 24 cm uncompensated.
        """
        self.palm(qpos_robot)
        return self.gravity_forces()[:self.n_actuators]

    def to_action(self, joint_targets, gravity=None):
        """Joint targets (rad or m, shape (nu,)) to the env's action in [-1, 1].

        ``gravity`` (from :meth:`gravity`) is added as feed-forward control,
        ``gravity / gain``, so the servos settle on the targets instead of below.
        """
        ctrl = np.asarray(joint_targets) * self.ctrl_per_rad
        if gravity is not None:
            ctrl = ctrl + gravity / self.model.actuator_gainprm[:, 0]
        return np.clip((ctrl - self.act_mean) / self.act_rng, -1.0, 1.0).astype(np.float32)


def servo_targets(q, dq, memory, gain, integral_gain, damping_gain, low, high):
    """PID servo targets (rad or m, clipped to [low, high]) for the joints at ``q`` and the IK step ``dq``.

    ``q + gain * dq + bias - damping_gain * (q - q_previous)``: the bias
    integrates ``integral_gain * dq`` (within +-0.3) and works off gravity's
    sag, the last term brakes the heavy, underdamped arm. ``memory`` (a dict,
    empty at the start of an episode) keeps the bias and the previous ``q``.
    """
    bias = np.clip(memory.get("bias", 0.0) + integral_gain * dq, -0.3, 0.3)
    velocity = q - memory.get("q", q)
    memory.update(bias=bias, q=q.copy())
    return np.clip(q + gain * dq + bias - damping_gain * velocity, low, high)


def grasp_pose(kinematics, flex=1.5, thumb=(0.5, 1.2, 0.0, 0.3, -0.6)):
    """Joint targets of a closed hand (shape (nu,)): fingers flexed by ``flex`` rad, thumb set.

    ``thumb`` gives THJ4..THJ0 (rad). Arm entries are 0 (the arm is set by IK).
    """
    pose = np.zeros(kinematics.n_actuators)
    for finger in FINGERS:
        for joint in ("J2", "J1", "J0"):
            pose[kinematics.joint(finger + joint)] = flex
    for value, joint in zip(thumb, ("THJ4", "THJ3", "THJ2", "THJ1", "THJ0")):
        pose[kinematics.joint(joint)] = value
    return pose


class AdroitDemonstrator:
    """A scripted Adroit controller: a little state machine of reach, grasp and move phases.

    Subclasses list their phases in order as an ``enum.IntEnum`` ``Phase``
    (numbered from 0), say how to read the observation (:meth:`read`) and
    where the palm should go in each phase (:meth:`plan`); this class runs the phases,
    the inverse kinematics and the conversion to actions, and adds Gaussian
    action noise of std ``action_noise`` (drawn from the generator given to
    :meth:`reset`, so episodes are reproducible).
    """

    env_id = None
    arm_joints = ()
    Phase = None  # an enum.IntEnum of the phases in the order they run, from 0
    keep_orientation = True
    arm_gain = 2.5

    def __init__(self, action_noise=0.0):
        self.action_noise = action_noise
        self.kinematics = HandKinematics(self.env_id, self.arm_joints)
        self.start_axes = self.kinematics.palm_axes(np.zeros(self.kinematics.n_actuators))
        self.open_pose = np.zeros(self.kinematics.n_actuators)
        self.closed_pose = grasp_pose(self.kinematics)
        self.start_episode(np.random.default_rng(0))

    def __repr__(self):
        return f"{type(self).__name__}(action_noise={self.action_noise})"

    def start_episode(self, rng):
        """Start a new episode; ``rng`` (numpy Generator) draws the action noise."""
        self.rng = rng
        self.phase, self.phase_steps, self.memory = self.Phase(0), 0, {}

    def ik_settings(self):
        """Keyword arguments for :meth:`HandKinematics.ik_step` in the current phase."""
        return dict(gain=self.arm_gain)

    def next_phase(self):
        """Go on to the phase after this one (its step count from 0)."""
        self.phase, self.phase_steps = self.Phase(self.phase + 1), 0

    def __call__(self, observation):
        observation = np.asarray(observation, dtype=np.float64)
        state = self.read(observation)
        self.phase_steps += 1
        plan = self.plan(state)
        palm_target, hand_pose = plan[:2]
        palm_axes, turn_weight = plan[2:] if len(plan) == 4 else (
            self.start_axes if self.keep_orientation else None, 0.3)
        targets = hand_pose.copy()
        if len(self.arm_joints):
            targets[self.kinematics.arm] = self.kinematics.ik_step(
                state["q"], state["palm"], palm_target, self.memory, palm_axes=palm_axes, turn_weight=turn_weight,
                **self.ik_settings())
        return self._action(targets, state["q"])

    def _action(self, joint_targets, q):
        """The action (float32, shape (nu,)) for ``joint_targets``: gravity feed-forward at ``q``, action noise."""
        action = self.kinematics.to_action(joint_targets, self.kinematics.gravity(q))
        if self.action_noise > 0:
            action = np.clip(action + self.rng.normal(0.0, self.action_noise, action.shape), -1, 1)
        return action.astype(np.float32)


# DoorDemonstrator's phases, in the order they run (its docstring says what each does).
DoorPhase = enum.IntEnum("DoorPhase", "REACH GRIP PRESS PULL BACK_OUT PAST_EDGE BEHIND PUSH", start=0)


class DoorDemonstrator(AdroitDemonstrator):
    """Door: press the lever down, pull the door ajar, go round its free edge and push it open from inside.

    Phases (:data:`DoorPhase`): REACH the grip point (14.5 cm
    along the lever from its pivot; the lever ends at 20 cm: the press needs
    torque against the latch's friction, but gripped at 18 cm the press of
    low doors ran the hand into the table; fast until 12 cm from it), GRIP:
    close the hand, PRESS: the palm
    aims ahead along the lever's arc (never below 8 cm above the table)
    while the forearm (ARRz) rolls with the latch, until the latch passes
    1.3 rad (measured: the door swings freely from about 1.3 rad; at 1.2 the
    bolt still drags), PULL the grip point,
    slid to 12 cm along the lever, round the hinge (aim 0.25 rad ahead, the
    palm yawing with the door) until the door is 0.25 rad open. Then the
    hand lets go and goes round the door's free edge, on waypoints fixed to
    the swinging door (door frame: origin at the hinge, x along the closed
    door's x, so the door lies at x < 0, y out of its outer face; at the
    height the hand let go at, so it does not lift the lever): BACK_OUT
    to 27 cm in front of the door (clear of the lever), PAST_EDGE: out past
    the free edge (70 cm from the hinge), BEHIND: in behind the
    door (10 cm behind its plane), PUSH: the palm aims at a point 50 cm
    from the hinge, 9 cm behind the door and 0.3 rad ahead of it, so the
    back of the hand sweeps the door's inner face open. The push flings the
    door (up to 5 rad/s) against its 1.57 rad stop, where its hinge friction
    holds it.
    Why not pull it open by the lever: the lever stands 15 cm out from the
    door face, and at a door angle of 1.35 rad that point is 2-12 cm beyond
    the arm's reach for doors placed to the right (the arm's yaw ARRy ends
    at 0.75 rad); the pull stalled at 0.7-1.45 rad (2/50 successes). The
    door's inner face near the free edge is within reach at every angle.
    Time is the constraint (the door must be past 1.35 rad by step 175), so
    the moves round the door use a larger gain and step and drive the arm's
    slide (ARTz, the slowest joint) with its full control range (servo
    targets up to 1.25 m, past its 0.5 m joint limit: more force).

    Observation (39): qpos[1:28] (ARTz is left out), latch, hinge, palm,
    handle, palm - handle, door-open flag. ARTz is recovered from the palm
    position (it is a slide along the arm's first axis, so the Jacobian does
    not depend on it).
    """

    env_id = "AdroitHandDoor-v1"
    arm_joints = ("ARTz", "ARRx", "ARRy", "ARRz", "WRJ1", "WRJ0")

    Phase = DoorPhase
    grip_at = 0.145      # m from the lever's pivot while reaching and pressing (0.14-0.155: 44-48/50 successes)
    pull_grip_at = 0.12  # m from the pivot while pulling (at 0.14 the grip slipped in 6 of 20 noisy episodes)
    reach_tolerance = 0.04  # m: the reach ends this close to the grip point (the fingers meet the lever)
    reach_step = 0.08    # m: longest palm step the reach asks for
    reach_slow_within = 0.12  # m: farther from the grip point than this the reach goes faster
    reach_fast_gain = 4.0
    reach_fast_step = 0.2
    max_roll = 1.8       # rad: the forearm roll (ARRz) reaches 2 rad
    press_lead = 0.6     # rad: the press aims this far ahead along the lever's arc
    press_steps = 80     # steps of pressing before pulling anyway
    press_floor = 0.08   # m: lowest palm height the press aims at (the little finger hit the table below ~0.05)
    press_grip_min = 0.1  # m from the pivot: nearest the press aim slides towards it
    latch_open = 1.3     # rad
    pull_lead = 0.25     # rad: how far round the hinge the pull aims ahead of the lever
    pull_turn_weight = 0.1
    pull_gain = 2.5
    pull_step = 0.1      # m: longest palm step the pull asks for
    release_at = 0.25    # rad of door angle: the hand lets go of the lever and goes round the door
    # Waypoints round the door, (x, y) in m in the door's frame (x < 0 along the door, y out of its outer face);
    # each phase ends when the palm has passed the given coordinate (or after round_steps).
    back_out = (-0.45, -0.27)  # ends in front of y = -0.22 (the lever is at -0.15 to -0.17)
    past_edge = (-0.70, -0.22)  # ends beyond x = -0.60 (the free edge's outer surface is at -0.56)
    behind = (-0.65, 0.10)      # ends behind y = 0.02 (the door's inner face is at 0.05)
    push_point = (-0.50, 0.09)  # pushed round the hinge push_lead ahead of the door
    back_out_done, past_edge_done, behind_done = -0.22, -0.60, 0.02  # m (door frame y, x, y)
    round_steps = 30     # longest a move round the door may take (steps)
    push_lead = 0.3      # rad
    round_gain = 4.0
    round_step = 0.2     # m: longest palm step asked for round the door
    round_turn_weight = 0.1  # the palm keeps the orientation it let go with

    def __init__(self, action_noise=0.0):
        super().__init__(action_noise)
        kin = self.kinematics
        low, high = kin.q_low[kin.arm].copy(), kin.q_high[kin.arm].copy()
        slide = kin.joint("ARTz")
        low[0], high[0] = kin.model.actuator_ctrlrange[slide] / kin.ctrl_per_rad[slide]  # -0.75, 1.25 m
        self.round_limits = (low, high)

    def read(self, observation):
        kin = self.kinematics
        q = np.zeros(kin.n_actuators)
        q[1:28] = observation[:27]
        palm = observation[29:32]
        base_palm = kin.palm(q)
        q[0] = np.dot(palm - base_palm, kin.data.xaxis[0])
        return dict(q=q, palm=palm, handle=observation[32:35], latch=observation[27], hinge=observation[28])

    def door_point(self, point, angle):
        """World position of ``point`` (m, door frame, see the class docstring) with the door at ``angle`` (rad)."""
        rotation = np.array([[np.cos(angle), -np.sin(angle)], [np.sin(angle), np.cos(angle)]])
        return np.r_[self.hinge[:2] + rotation @ np.asarray(point), self.round_height]

    def plan(self, s):
        if self.phase == DoorPhase.REACH and self.phase_steps == 1:
            # The hinge is 0.31 m right of and 0.15 m behind the handle of the closed door (model geometry).
            self.hinge = s["handle"] + [0.31, 0.15, 0.0]
            self.handle_height = s["handle"][2]
        grasp = self.lever_point(s, self.grip_at)
        self.reach_distance = np.linalg.norm(s["palm"] - grasp)
        door = s["hinge"]
        if self.phase == DoorPhase.REACH and (self.reach_distance < self.reach_tolerance or self.phase_steps > 40):
            self.next_phase()
        if self.phase == DoorPhase.GRIP and self.phase_steps > 6:
            self.next_phase()
        if self.phase == DoorPhase.PRESS and (s["latch"] > self.latch_open or self.phase_steps > self.press_steps):
            self.next_phase()
        if self.phase == DoorPhase.PULL and door > self.release_at:
            self.next_phase()
            self.release_axes = self.kinematics.palm_axes(s["q"])
            self.round_height = s["palm"][2]  # the moves round the door keep the height the hand let go at
            self.memory.clear()  # the press's integral bias would fight the moves round the door
        if DoorPhase.BACK_OUT <= self.phase <= DoorPhase.BEHIND:
            rotation = np.array([[np.cos(door), np.sin(door)], [-np.sin(door), np.cos(door)]])
            x, y = rotation @ (s["palm"][:2] - self.hinge[:2])  # the palm in the door's frame
            passed = {DoorPhase.BACK_OUT: y < self.back_out_done, DoorPhase.PAST_EDGE: x < self.past_edge_done,
                      DoorPhase.BEHIND: y > self.behind_done}[self.phase]
            if passed or self.phase_steps > self.round_steps:
                self.next_phase()
        # The palm rolls with the lever (about the world y axis; the forearm's ARRz does it).
        roll = min(s["latch"], self.max_roll)
        axes = np.array([[np.cos(roll), 0, np.sin(roll)], [0, 1, 0], [-np.sin(roll), 0, np.cos(roll)]]) @ self.start_axes
        if self.phase == DoorPhase.REACH:
            return grasp, self.open_pose, axes, 0.3
        if self.phase == DoorPhase.GRIP:
            return grasp, self.closed_pose, axes, 0.3
        if self.phase == DoorPhase.PRESS:  # first straight down, then aim further round the lever's arc
            if s["latch"] < 0.8:
                return s["palm"] + [-0.02, 0.0, -0.05], self.closed_pose, axes, 0.3
            # Aim ahead round the arc, nearer the pivot if the grip point would take the hand into the table.
            ahead = s["latch"] + self.press_lead
            reach = (self.handle_height - self.press_floor) / max(np.sin(ahead), 1e-3)
            distance = np.clip(reach, self.press_grip_min, self.grip_at)
            return self.lever_point(dict(s, latch=ahead), distance), self.closed_pose, axes, 0.3
        if self.phase == DoorPhase.PULL:  # lead the grip point round the hinge, the palm yawing with the door (+z)
            axes = np.array([[np.cos(door), -np.sin(door), 0], [np.sin(door), np.cos(door), 0], [0, 0, 1]]) @ axes
            grip = self.lever_point(s, self.pull_grip_at)
            radius = grip[:2] - self.hinge[:2]
            turn = self.pull_lead
            ahead = np.array([[np.cos(turn), -np.sin(turn)], [np.sin(turn), np.cos(turn)]]) @ radius
            return grip + np.r_[ahead - radius, 0.0], self.closed_pose, axes, self.pull_turn_weight
        if self.phase <= DoorPhase.BEHIND:
            waypoint = {DoorPhase.BACK_OUT: self.back_out, DoorPhase.PAST_EDGE: self.past_edge,
                        DoorPhase.BEHIND: self.behind}[self.phase]
            return self.door_point(waypoint, door), self.open_pose, self.release_axes, self.round_turn_weight
        return (self.door_point(self.push_point, door + self.push_lead), self.open_pose, self.release_axes,
                self.round_turn_weight)

    def ik_settings(self):
        if self.phase >= DoorPhase.BACK_OUT:  # round the door and push: fast moves, the slide at full control range
            return dict(gain=self.round_gain, max_step=self.round_step, limits=self.round_limits)
        if self.phase == DoorPhase.PULL:  # the pull drags the door: longer palm steps
            return dict(gain=self.pull_gain, max_step=self.pull_step)
        if self.phase == DoorPhase.PRESS:  # the latch's friction (5 N m) needs the integral term at once
            return dict(gain=self.arm_gain, integral_gain=0.2)
        if self.phase == DoorPhase.REACH:
            if self.reach_distance > self.reach_slow_within:
                return dict(gain=self.reach_fast_gain, max_step=self.reach_fast_step)
            return dict(gain=self.arm_gain, max_step=self.reach_step)
        return dict(gain=self.arm_gain)

    def lever_point(self, s, distance):
        """World point ``distance`` (m) along the lever from its pivot, 1 cm in front of it.

        The lever (15 cm to the handle site) turns about the latch's y axis by ``latch`` rad.
        """
        latch = s["latch"]
        pivot = s["handle"] - [0.15 * np.cos(latch), 0.0, -0.15 * np.sin(latch)]
        return pivot + [distance * np.cos(latch), -0.01, -distance * np.sin(latch)]


# RelocateDemonstrator's phases, in the order they run (its docstring says what each does).
RelocatePhase = enum.IntEnum("RelocatePhase", "REACH DESCEND GRASP CARRY", start=0)


class RelocateDemonstrator(AdroitDemonstrator):
    """Relocate: REACH above the ball, DESCEND, GRASP (close the hand), CARRY the ball to the target.

    Observation (39): qpos[:30] (6 arm + 24 hand), palm - ball, palm - target,
    ball - target; the palm comes from the model's kinematics. The arm's
    vertical slide starts on its lower limit, so the palm reaches the table by
    tilting the forearm: the reach keeps the palm at the orientation of a
    0.45 rad tilt (ARRx), the carry keeps the orientation it grasped with.
    The ball is grasped 3.5 cm ahead of the palm site, so the curling
    fingers close round it rather than in front of it.
    The arm's servo target is the plain proportional step ``q + 2.5 dq``
    (no integral bias, no velocity brake; :meth:`ik_settings`): relocate's
    observation has no velocities, and a tree policy fitted to the data sees
    only the observation, so the action should be a function of it. Measured
    (env seeds 0..49, no noise): 48/50 successes, return 1692 ± 577; with the
    PID's hidden state 45/50, 1297 ± 632.
    """

    env_id = "AdroitHandRelocate-v1"
    arm_joints = ("ARTx", "ARTy", "ARTz", "ARRx", "ARRy", "ARRz", "WRJ1", "WRJ0")
    Phase = RelocatePhase
    reach_tilt = 0.45   # rad of ARRx in the reaching orientation
    grasp_offset = np.array([0.0, -0.035, 0.0])  # palm site relative to the ball (m)

    def __init__(self, action_noise=0.0):
        super().__init__(action_noise)
        tilted = np.zeros(self.kinematics.n_actuators)
        tilted[self.kinematics.joint("ARRx")] = self.reach_tilt
        self.reach_axes = self.kinematics.palm_axes(tilted)
        self.closed_pose = grasp_pose(self.kinematics, flex=1.3)

    def read(self, observation):
        q = observation[:30].copy()
        palm = self.kinematics.palm(q)
        return dict(q=q, palm=palm, ball=palm - observation[30:33], target=palm - observation[33:36])

    def plan(self, s):
        grasp = s["ball"] + self.grasp_offset
        above = grasp + [0.0, 0.0, 0.08]
        if self.phase == RelocatePhase.REACH and (np.linalg.norm(s["palm"] - above) < 0.02 or self.phase_steps > 50):
            self.next_phase()
        if self.phase == RelocatePhase.DESCEND and (np.linalg.norm(s["palm"] - grasp) < 0.012 or self.phase_steps > 35):
            self.next_phase()
            self.grasp_axes = self.kinematics.palm_axes(s["q"])
        if self.phase == RelocatePhase.GRASP and self.phase_steps > 15:
            self.next_phase()
        if self.phase == RelocatePhase.REACH:
            return above, self.open_pose, self.reach_axes, 0.3
        if self.phase == RelocatePhase.DESCEND:
            return grasp, self.open_pose, self.reach_axes, 0.3
        if self.phase == RelocatePhase.GRASP:
            return grasp, self.closed_pose, self.grasp_axes, 0.5
        return s["palm"] + (s["target"] - s["ball"]), self.closed_pose, self.grasp_axes, 0.5

    def ik_settings(self):
        """Proportional IK only: no hidden integral or previous-q state (see the class docstring)."""
        return dict(gain=self.arm_gain, integral_gain=0.0, damping_gain=0.0)


# HammerDemonstrator's phases, in the order they run (its docstring says what each does).
HammerPhase = enum.IntEnum("HammerPhase", "REACH GRASP LIFT AIM_FAR AIM_NEAR DRIVE", start=0)


class HammerDemonstrator(AdroitDemonstrator):
    """Hammer: grasp the handle near the head, lift, bring the head's flat face onto the nail, push it in.

    Phases (:data:`HammerPhase`): REACH the handle (palm site 5 cm from its
    centre towards the head, 4 cm behind and 2 cm above it: the curling
    fingers close round it, and the grip sits near the hammer's centre of
    mass), GRASP: close the hand, LIFT, AIM_FAR and AIM_NEAR: the head's
    face (computed from the observed hammer pose) goes to points 8 cm, then
    4 cm, in front of the nail head on the nail's axis, DRIVE: the face aims 3 cm beyond the nail head
    (which moves as the nail goes in), so it keeps pushing against the
    nail's 2.5 N friction until the nail is in (9 cm).
    The arm has two rotations (ARRx, ARRy) plus the wrist (WRJ1, WRJ0): the
    palm never gets within 15 cm (in y) of the nail, so the hammer itself
    reaches forward. From AIM_FAR on inverse kinematics steers the face, a
    point taken as fixed to the palm body (``mujoco.mj_jac``), with a
    preferred posture in the null space (wrist flexed and turned so the face
    points along the nail; ARRx set by the nail's height) that keeps the
    solution on the branch that reaches; the drive holds the weak wrist
    servos (10 N m/rad) mostly still and pushes with the arm.

    Observation (46): qpos[:27] (26 robot joints and the nail's slide),
    qvel[-6:], palm, hammer position, hammer angles (Euler, as
    ``gymnasium_robotics.utils.rotations``), nail head, nail impact.
    """

    env_id = "AdroitHandHammer-v1"
    arm_joints = ("ARRx", "ARRy", "WRJ1", "WRJ0")
    Phase = HammerPhase
    keep_orientation = False
    grasp_offset = np.array([-0.05, -0.04, 0.02])  # palm site relative to the handle's centre (m)
    face_in_hammer = np.array([-0.24, 0.0, -0.04])  # centre of the head's flat face, hammer body frame (m)
    aim_far = 0.08       # m in front of the nail head: first aim point
    aim_near = 0.04      # m in front of the nail head: second aim point
    drive_beyond = 0.03  # m beyond the nail head while driving
    strike_gain = 2.5
    strike_step = 0.04   # m: longest face step asked for
    strike_posture = np.array([0.0, -0.15, -0.3, -0.4])  # ARRx, ARRy, WRJ1, WRJ0 (rad) for a nail 0.2 m high
    posture_per_height = -1.0  # rad of ARRx per m of nail height above 0.2 m (the board's height is random)
    posture_gain = 1.0
    drive_wrist_weight = 0.2  # the wrist's share of the drive (Jacobian columns scaled)

    def __init__(self, action_noise=0.0):
        super().__init__(action_noise)
        kin = self.kinematics
        board = mujoco.mj_name2id(kin.model, mujoco.mjtObj.mjOBJ_BODY, "nail_board")
        mujoco.mj_kinematics(kin.model, kin.data)
        # The nail slides along -z of its board (joint axis 0 0 -1): driving it in is along this world direction.
        self.nail_axis = -kin.data.xmat[board].reshape(3, 3)[:, 2].copy()
        self.palm_body = kin.model.site_bodyid[kin.palm_site]
        self.closed_pose = grasp_pose(kin, flex=1.3)  # 1.5 pinches the handle against the table instead

    def read(self, observation):
        from gymnasium_robotics.utils.rotations import euler2mat

        q = np.zeros(self.kinematics.n_actuators)
        q[:] = observation[:self.kinematics.n_actuators]
        hammer = observation[36:39]
        return dict(q=q, palm=observation[33:36], hammer=hammer, nail=observation[42:45],
                    face=hammer + euler2mat(observation[39:42]) @ self.face_in_hammer)

    def plan(self, s):
        grasp = s["hammer"] + self.grasp_offset
        far = s["nail"] - self.aim_far * self.nail_axis
        near = s["nail"] - self.aim_near * self.nail_axis
        if self.phase == HammerPhase.REACH and (np.linalg.norm(s["palm"] - grasp) < 0.02 or self.phase_steps > 40):
            self.next_phase()
        if self.phase == HammerPhase.GRASP and self.phase_steps > 15:
            self.next_phase()
        if self.phase == HammerPhase.LIFT and self.phase_steps > 20:
            self.next_phase()
        if self.phase == HammerPhase.AIM_FAR and (np.linalg.norm(s["face"] - far) < 0.02 or self.phase_steps > 50):
            self.next_phase()
        if self.phase == HammerPhase.AIM_NEAR and (np.linalg.norm(s["face"] - near) < 0.015 or self.phase_steps > 25):
            self.next_phase()
        if self.phase == HammerPhase.REACH:
            return grasp, self.open_pose
        if self.phase == HammerPhase.GRASP:
            return grasp, self.closed_pose
        if self.phase == HammerPhase.LIFT:
            return s["palm"] + [0.0, 0.0, 0.03], self.closed_pose
        # From here the target is the face's, not the palm's (see __call__).
        if self.phase == HammerPhase.AIM_FAR:
            return far, self.closed_pose
        if self.phase == HammerPhase.AIM_NEAR:
            return near, self.closed_pose
        return s["nail"] + self.drive_beyond * self.nail_axis, self.closed_pose

    def __call__(self, observation):
        observation = np.asarray(observation, dtype=np.float64)
        if self.phase < HammerPhase.AIM_FAR:  # reach, grasp and lift steer the palm
            return super().__call__(observation)
        state = self.read(observation)
        self.phase_steps += 1
        face_target, hand_pose = self.plan(state)
        targets = hand_pose.copy()
        targets[self.kinematics.arm] = self.face_step(state, face_target)
        return self._action(targets, state["q"])

    def face_step(self, s, face_target, damping=0.05, damping_gain=3.0, integral_gain=0.05):
        """Arm and wrist joint targets (rad, shape (4,)) that move the hammer's face towards ``face_target``.

        Damped least squares as in :meth:`HandKinematics.ik_step`, on the
        Jacobian of the face's world point taken as fixed to the palm body,
        plus a pull towards the strike posture in the Jacobian's null space.
        """
        kin = self.kinematics
        kin.palm(s["q"])
        jac = np.zeros((3, kin.model.nv))
        mujoco.mj_jac(kin.model, kin.data, jac, None, s["face"], self.palm_body)
        jac = jac[:, kin.arm]
        if self.phase == HammerPhase.DRIVE:  # drive with the arm, the wrist only steering
            jac[:, 2:] *= self.drive_wrist_weight
        error, _ = limit_norm(face_target - s["face"], self.strike_step)
        q = s["q"][kin.arm]
        posture = self.strike_posture + [self.posture_per_height * (s["nail"][2] - 0.2), 0.0, 0.0, 0.0]
        dq = dls_step(jac, error, damping, null_step=self.posture_gain * (posture - q))
        return servo_targets(q, dq, self.memory, self.strike_gain, integral_gain, damping_gain,
                             kin.q_low[kin.arm], kin.q_high[kin.arm])


# PenDemonstrator's phases, in the order they run (its docstring says what each does).
PenPhase = enum.IntEnum("PenPhase", "HOLD", start=0)


class PenDemonstrator(AdroitDemonstrator):
    """Pen: HOLD the pen still in the open hand (no reorientation strategy).

    Succeeds only when the random goal orientation happens to be close to
    the pen's starting orientation; a floor, not a solution.
    """

    env_id = PEN_ENV_ID
    arm_joints = ()
    Phase = PenPhase

    def read(self, observation):
        return dict(q=observation[:24], palm=None)

    def plan(self, s):
        return None, self.open_pose


DEMONSTRATORS = {"door": DoorDemonstrator, "hammer": HammerDemonstrator,
                 "relocate": RelocateDemonstrator, "pen": PenDemonstrator}


def measure_demonstrator(task, episodes=50, seed=0, action_noise=0.0, progress=False):
    """Success rate and mean return of the task's demonstrator over seeded episodes.

    Episode ``i`` resets with ``seed + i``. Returns a dict with ``success_rate``
    (0-1), ``mean_return``, ``std_return`` and ``episodes``.
    """
    from tqdm.auto import tqdm

    from ..rollout import run_episode

    env_id = TASKS[task][0]
    env = gym.make(env_id)
    demonstrator = DEMONSTRATORS[task](action_noise=action_noise)
    rng = np.random.default_rng(seed)
    runs = [run_episode(demonstrator, env, seed + index, rng=rng, keep_infos=True)
            for index in tqdm(range(episodes), desc=f"{task} demonstrator", disable=not progress)]
    returns = [run.total_reward for run in runs]
    successes = [episode_success([bool(info["success"]) for info in run.infos[1:]], task) for run in runs]
    env.close()
    return dict(success_rate=float(np.mean(successes)), mean_return=float(np.mean(returns)),
                std_return=float(np.std(returns)), episodes=episodes)


def write_demonstrator_table(path, episodes=50, seed=0, data_noise=0.02):
    """Measure every task's demonstrator and write a CSV row per task.

    Columns: success rate and return without action noise (the reference
    demonstrator) and, unless ``data_noise`` is None, with that Gaussian
    action noise (the datasets use 0.02).
    Command: ``python -m dtp_course.demonstrators.adroit`` (writes
    ``results/adroit_demonstrators.csv``; about two minutes per task on one core).
    """
    import csv
    import time

    rows = []
    for task in TASKS:
        start = time.perf_counter()
        clean = measure_demonstrator(task, episodes, seed)
        row = {"task": task, "env_id": TASKS[task][0], "episodes": episodes,
               "success_rate": clean["success_rate"], "mean_return": round(clean["mean_return"], 1),
               "std_return": round(clean["std_return"], 1)}
        if data_noise:
            noisy = measure_demonstrator(task, episodes, seed, action_noise=data_noise)
            row.update(data_noise=data_noise, noisy_success_rate=noisy["success_rate"],
                       noisy_mean_return=round(noisy["mean_return"], 1))
        rows.append({**row, "seconds": round(time.perf_counter() - start, 1)})
    with open(path, "w", newline="") as handle:
        writer = csv.DictWriter(handle, fieldnames=list(rows[0]))
        writer.writeheader()
        writer.writerows(rows)
    return rows


if __name__ == "__main__":
    from ..config import REPO_ROOT

    for result in write_demonstrator_table(REPO_ROOT / "results" / "adroit_demonstrators.csv", data_noise=None):
        print(result)
