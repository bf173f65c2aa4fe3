"""Scripted demonstrators for Franka Kitchen (microwave, kettle, light switch, slide cabinet, burners, hinge cabinet).

``FrankaKitchen-v1`` (gymnasium-robotics) drives the 7-joint Panda arm and
its two fingers with *position servos* (kp 870 on joints 1-4, 120 on 5-7,
500 on the fingers, joint damping 100 / 10), but its action is a joint
*velocity*: the env sets each servo's target to ``q_observed + 2 * a * dt``
(a in [-1, 1], dt = 0.08 s: 40 substeps of 2 ms). So a scripted controller

1. reads the joint angles and the kitchen's object joints from the 30-dim
   observation and copies them into a private MuJoCo model;
2. decides where the end-effector site should go (a handle, a knob, the
   kettle's grip) and takes one damped least-squares step on that site's
   Jacobian (``mujoco.mj_jacSite``), position plus orientation;
3. adds gravity feed-forward: a servo only pushes when it lags its target,
   so the arm sags by ``g(q) / kp`` (``g`` from ``mujoco.mj_rne``) unless the
   target is raised by that much;
4. turns the joint target into the velocity action
   ``a = (q_target + g / kp - q_observed) / (2 dt)``.

Each subtask is a short phase machine (reach a point in front of the part,
touch or grip it, drive it along its own joint, back off); a
:class:`KitchenDemonstrator` chains subtasks in a given order. Only the
observation is read (it holds every object's joint), plus a few numbers kept
from earlier steps, so it is an ordinary ``action = demonstrator(observation)``
callable with ``start_episode(rng)``; with the same generator it repeats itself.

The env, ``dtp/FrankaKitchen-v0`` (FrankaKitchen-v1 with the target set and
its 30 joint positions as the observation), is :mod:`dtp_course.envs.kitchen`;
its names are also importable from here.
"""

import enum

import gymnasium as gym
import numpy as np

from ..envs.kitchen import (  # noqa: F401  (the env's names, kept importable from here)
    _GOALS,
    ALL_TASKS,
    BONUS_THRESH,
    DT,
    ENV_ID,
    EPISODE_STEPS,
    MIXED_ENV_ID,
    MIXED_TARGET_TASKS,
    OBSERVATION_NAMES,
    POSITIONS,
    TARGET_TASKS,
    VELOCITY_SCALE,
    FlatKitchen,
    completed_tasks,
    make_env,
    object_qpos,
)
from ..errors import InvalidInputError
from .kinematics import SiteKinematics, dls_step_within_limits, limit_norm, orientation_error

__all__ = ["ENV_ID", "TARGET_TASKS", "ALL_TASKS", "KitchenKinematics", "KitchenDemonstrator", "PartPhase",
           "KettlePhase", "make_env", "completed_tasks", "measure_demonstrator", "OBSERVATION_NAMES"]

# Gripper orientations (columns = the end-effector site's axes in the world; its z axis points out of the hand,
# the fingers close along its y axis). FORWARD is the start pose's: pointing +y into the kitchen, fingers along x.
FORWARD = np.array([[0.0, 1.0, 0.0], [0.0, 0.0, 1.0], [1.0, 0.0, 0.0]])
DOWN = np.array([[0.0, 1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, -1.0]])


def turn_about_y(axes, angle):
    """``axes`` (3 x 3) turned by ``angle`` (rad) about the world y axis."""
    c, s = np.cos(angle), np.sin(angle)
    return np.array([[c, 0.0, s], [0.0, 1.0, 0.0], [-s, 0.0, c]]) @ axes


class KitchenKinematics(SiteKinematics):
    """A private copy of the kitchen model: end-effector pose, Jacobian, gravity, site positions."""

    def __init__(self):
        env = make_env()
        super().__init__(env.unwrapped.model)
        env.close()
        self.ee_site = self.site("end_effector")
        self.kp = self.model.actuator_gainprm[:9, 0].copy()
        self.q_low = self.model.jnt_range[:9, 0] + 0.01
        self.q_high = self.model.jnt_range[:9, 1] - 0.01

    def set(self, qpos):
        """Pose the private model at ``qpos`` (shape (30,)): kinematics and what the Jacobians need."""
        self.pose(qpos)

    def site_pos(self, name, qpos):
        """World position (m) of site ``name`` at ``qpos``."""
        self.set(qpos)
        return self.data.site_xpos[self.site(name)].copy()

    def ee(self, qpos):
        """End-effector site position (m) and axes (3 x 3) at ``qpos``."""
        self.set(qpos)
        return self.data.site_xpos[self.ee_site].copy(), self.data.site_xmat[self.ee_site].reshape(3, 3).copy()

    def ik_step(self, qpos, target, axes=None, turn_weight=0.5, damping=0.05, max_step=0.04, gain=1.5,
                rest=None, rest_gain=0.05):
        """Arm joint targets (rad, shape (7,)) one damped least-squares step towards ``target``.

        ``dq = J^T (J J^T + damping^2 I)^-1 e`` on the end-effector site's
        Jacobian (arm joints only; :func:`~.kinematics.dls_step_within_limits`);
        ``e`` is the position error (m, at most ``max_step``) and, with
        ``axes``, the orientation error weighted by ``turn_weight``. A pull
        towards the joint angles ``rest`` acts in the null space (the arm has
        one spare degree of freedom).
        """
        self.set(qpos)
        jac_pos, jac_rot = self.site_jacobians(self.ee_site)
        error, _ = limit_norm(np.asarray(target, dtype=float) - self.data.site_xpos[self.ee_site], max_step)
        jac = jac_pos[:, :7]
        if axes is not None:
            turn = orientation_error(self.data.site_xmat[self.ee_site].reshape(3, 3), axes)
            error = np.concatenate([error, turn_weight * np.clip(turn, -0.3, 0.3)])
            jac = np.vstack([jac, turn_weight * jac_rot[:, :7]])
        q = qpos[:7]
        low, high = self.q_low[:7], self.q_high[:7]
        null_step = None if rest is None else rest_gain * (rest - q)
        dq = dls_step_within_limits(jac, error, damping, q, low, high, null_step=null_step, solves=3)
        return np.clip(q + gain * dq, low, high)

    def gravity(self, qpos):
        """Joint forces (N m, shape (9,)) that hold the robot still against gravity at ``qpos``."""
        self.set(qpos)
        return self.gravity_forces()[:9]

    def to_action(self, observation, joint_targets):
        """Joint targets (shape (9,)) to the env's velocity action, with gravity feed-forward."""
        q_observed = np.asarray(observation[:9], dtype=np.float64)
        servo_target = joint_targets + self.gravity(object_qpos(observation)) / self.kp
        return np.clip((servo_target - q_observed) / (VELOCITY_SCALE * DT), -1.0, 1.0)


# ----------------------------------------------------------------------------- subtasks

KETTLE_AXES = turn_about_y(FORWARD, -np.pi / 2)  # pointing +y, fingers vertical (the handle bar runs along x);
# the turn is -90 degrees: joint 7 starts at 1.6 rad, and +90 would need 3.2 rad, past its 2.9 rad limit
OPEN, CLOSED = 0.04, 0.0  # finger targets (m)


def gripped(qpos, memory):
    """The fingers have closed on something (or on nothing) and stopped: phases end on what the state shows.

    Phase ends that the observation can see (rather than timers) let a policy fitted to the data tell
    "keep closing" from "start pulling" by looking at the fingers.
    """
    return qpos[7] + qpos[8] < 0.07 and memory.get("finger_speed", 1.0) < 0.02


def slipped(qpos):
    """The fingers have closed on nothing while holding a handle (m, both fingers together)."""
    return qpos[7] + qpos[8] < 0.015


AGAIN = "again"  # a phase's "done" value that sends its subtask back to its first phase


def released(qpos):
    """The fingers are open again (m, both fingers together)."""
    return qpos[7] + qpos[8] > 0.072


# The phases of Part's and Kettle's controllers, in the order they run (their docstrings say what each does).
PartPhase = enum.IntEnum("PartPhase", "APPROACH MOVE_IN CLOSE DRIVE LET_GO BACK_OFF", start=0)
KettlePhase = enum.IntEnum("KettlePhase", "APPROACH MOVE_IN CLOSE LIFT CARRY SET_DOWN LET_GO BACK_OUT", start=0)


class Part:
    """A jointed part driven by the gripper: where to touch it and how far to push its joint.

    Its controller's phases (:data:`PartPhase`): APPROACH a point in front of
    the part, MOVE_IN to the contact point, CLOSE the fingers on a handle (a
    lever is pushed with closed fingers: no wait), DRIVE the part along its
    joint, LET_GO (open the fingers), BACK_OFF the way the hand came.

    Parameters
    ----------
    site : str
        The part's site in the model (a handle, a lever, a knob).
    joint : int
        qpos address of the part's joint.
    drive_to : float
        Drive the joint until it passes this value (a little beyond the env's threshold).
    contact : array of shape (3,)
        End-effector position relative to the site while driving (m).
    approach : array of shape (3,)
        Where to come from, relative to the contact point (m).
    push : array of shape (3,)
        Extra offset of the drive's target (m): a lever is pushed beyond where its site goes.
    grip : bool
        Close the fingers on the part (handles) or push with closed fingers (levers).
    twist : float
        0 to move the part along its joint (the site follows its arc); otherwise the gripper turns about
        the world y axis by ``twist`` x the joint angle (knobs).
    lead : float
        How far ahead along the joint the drive aims (joint units).
    move_in_step : float or None
        Longest end-effector step while moving in from the approach point (m per env step); None: the
        demonstrator's ``speed``. A fast move-in swings the hand sideways by a few cm before it settles.
    """

    def __init__(self, site, joint, drive_to, contact, approach, grip, twist=0.0, lead=0.2, axes=FORWARD,
                 drive_steps=60, push=(0.0, 0.0, 0.0), move_in_step=None):
        self.site, self.joint, self.drive_to = site, joint, drive_to
        self.contact, self.approach = np.asarray(contact, float), np.asarray(approach, float)
        self.push = np.asarray(push, float)
        self.grip, self.twist, self.lead, self.axes, self.drive_steps = grip, twist, lead, axes, drive_steps
        self.move_in_step = move_in_step

    Phase = PartPhase

    def passed(self, qpos):
        start = 0.0
        return (qpos[self.joint] - self.drive_to) * np.sign(self.drive_to - start) >= 0

    def plan(self, kin, qpos, phase, steps, memory):
        """(target, axes, finger target, phase done?) for ``phase`` (a :data:`PartPhase`) of this part."""
        site = kin.site_pos(self.site, qpos)
        if phase == PartPhase.APPROACH:
            memory["site0"] = site
        contact = memory["site0"] + self.contact
        fingers = OPEN if self.grip else CLOSED
        ee, _ = kin.ee(qpos)
        if phase == PartPhase.APPROACH:  # in front of the part
            target = contact + self.approach
            return target, self.axes, fingers, np.linalg.norm(ee - target) < 0.02 or steps > 40
        if phase == PartPhase.MOVE_IN:
            target = contact
            if self.move_in_step is not None and np.linalg.norm(contact - ee) > self.move_in_step:
                target = ee + (contact - ee) * self.move_in_step / np.linalg.norm(contact - ee)
            return target, self.axes, fingers, np.linalg.norm(ee - contact) < 0.01 or steps > 20
        if phase == PartPhase.CLOSE:
            return contact, self.axes, CLOSED, not self.grip or gripped(qpos, memory) or steps > 10
        if phase == PartPhase.DRIVE:
            if self.grip and slipped(qpos):  # the handle slipped out: start again from where the part is now
                return contact, self.axes, OPEN, AGAIN
            sign = np.sign(self.drive_to)
            ahead = qpos.copy()
            ahead[self.joint] += sign * self.lead
            if self.twist:
                axes = turn_about_y(self.axes, self.twist * ahead[self.joint])
                return contact, axes, CLOSED, self.passed(qpos) or steps > self.drive_steps
            target = kin.site_pos(self.site, ahead) + self.contact + self.push
            return target, self.axes, CLOSED, self.passed(qpos) or steps > self.drive_steps
        if phase == PartPhase.LET_GO:
            axes = turn_about_y(self.axes, self.twist * qpos[self.joint]) if self.twist else self.axes
            return ee, axes, OPEN, not self.grip or released(qpos) or steps > 8
        # PartPhase.BACK_OFF: back the way the hand came
        target = ee + (self.approach if steps == 1 else 0.0)
        memory.setdefault("retreat", target)
        return memory["retreat"], None, OPEN, np.linalg.norm(ee - memory["retreat"]) < 0.03 or steps > 15


class Kettle:
    """Grip the kettle's handle bar from the front, lift it, carry it to the top left burner, set it down.

    Its controller's phases (:data:`KettlePhase`): APPROACH 12 cm in front of
    the handle bar, MOVE_IN (fingers round the bar), CLOSE the fingers, LIFT
    by ``lift``, CARRY to above the top left burner, SET_DOWN, LET_GO, and
    BACK_OUT straight out of the handle.
    """

    site, joint = "kettle_site", 23
    lift = 0.08       # m above the burners while carrying
    goal = np.array([-0.23, 0.75])  # the top left burner (the env's kettle goal x, y)
    Phase = KettlePhase

    def plan(self, kin, qpos, phase, steps, memory):
        """(target, axes, finger target, phase done?) for ``phase`` (a :data:`KettlePhase`)."""
        handle = kin.site_pos(self.site, qpos)
        ee, _ = kin.ee(qpos)
        if phase == KettlePhase.APPROACH:
            memory["handle0"] = handle
            target = handle + [0.0, -0.12, 0.0]
            return target, KETTLE_AXES, OPEN, np.linalg.norm(ee - target) < 0.02 or steps > 40
        if phase == KettlePhase.MOVE_IN:
            target = handle + [0.0, 0.0, 0.005]  # the fingers' midpoint sits 5 mm off the site
            return target, KETTLE_AXES, OPEN, np.linalg.norm(ee - target) < 0.012 or steps > 14
        if phase == KettlePhase.CLOSE:
            return handle, KETTLE_AXES, CLOSED, gripped(qpos, memory) or steps > 10
        # Nothing in the hand while lifting, carrying or setting down: start again from where the kettle is.
        if KettlePhase.LIFT <= phase <= KettlePhase.SET_DOWN and slipped(qpos):
            return handle, KETTLE_AXES, OPEN, AGAIN
        start = memory["handle0"]
        above_goal = np.array([self.goal[0], self.goal[1], start[2] + self.lift])
        if phase == KettlePhase.LIFT:
            target = start + [0.0, 0.0, self.lift]
            return target, KETTLE_AXES, CLOSED, np.linalg.norm(ee - target) < 0.02 or steps > 20
        if phase == KettlePhase.CARRY:
            return above_goal, KETTLE_AXES, CLOSED, np.linalg.norm(ee - above_goal) < 0.02 or steps > 35
        if phase == KettlePhase.SET_DOWN:
            target = above_goal - [0.0, 0.0, self.lift - 0.01]
            return target, KETTLE_AXES, CLOSED, np.linalg.norm(ee - target) < 0.02 or steps > 10
        if phase == KettlePhase.LET_GO:
            return ee, KETTLE_AXES, OPEN, released(qpos) or steps > 8
        # KettlePhase.BACK_OUT, straight back out of the handle: rising too would lift the kettle on the lower finger.
        target = memory.setdefault("retreat", ee + [0.0, -0.15, 0.0])
        return target, KETTLE_AXES, OPEN, np.linalg.norm(ee - target) < 0.03 or steps > 15


SUBTASKS = {
    # Microwave: grip the vertical handle bar, pull it round the door's hinge (the door opens towards the robot).
    "microwave": Part("microhandle_site", 22, -0.6, contact=[0.0, 0.0, 0.0], approach=[0.0, -0.12, 0.0], grip=True,
                      lead=0.25),
    # Slide cabinet: grip its handle bar and slide it right.
    "slide cabinet": Part("slide_site", 19, 0.25, contact=[0.0, 0.0, 0.0], approach=[0.0, -0.12, 0.0], grip=True,
                          lead=0.08),
    # Light switch: closed fingers to the right of the lever, push it left.
    "light switch": Part("light_site", 17, -0.55, contact=[0.07, -0.02, 0.0], approach=[0.0, -0.1, 0.0],
                         grip=False, lead=0.7, push=[-0.08, 0.0, 0.0]),
    # Burner knobs: grip the knob, turn the wrist about the knob's (y) axis.
    "bottom burner": Part("knob2_site", 11, -0.75, contact=[0.0, -0.03, 0.0], approach=[0.0, -0.1, 0.0], grip=True,
                          twist=-1.0, lead=0.4),
    # Top burner: the same, but move in at 2 cm per step. At full speed the hand swung 4-6 cm to the left on the
    # way in (the right finger touched the light switch lever 12 cm left of the knob, the left one landed on the
    # knob): 0 of 20 turned it.
    "top burner": Part("knob4_site", 15, -0.75, contact=[0.0, -0.03, 0.0], approach=[0.0, -0.1, 0.0], grip=True,
                       twist=-1.0, lead=0.4, move_in_step=0.02),
    "kettle": Kettle(),
    # Hinge cabinet: grip the right door's vertical handle bar and pull it round the door's hinge (it opens towards
    # the robot), like the microwave; move in at 2 cm per step (at full speed: 20/20, but every episode's first
    # grip slipped and was made again).
    "hinge cabinet": Part("hinge_site2", 21, 1.25, contact=[0.0, 0.0, 0.0], approach=[0.0, -0.12, 0.0], grip=True,
                          lead=0.25, move_in_step=0.02),
}


class KitchenDemonstrator:
    """Do ``tasks`` one after the other with the scripted subtask controllers.

    Parameters
    ----------
    tasks : sequence of str
        Subtasks in order (keys of ``SUBTASKS``).
    action_noise : float
        Std of Gaussian noise added to the action (drawn from the generator given to :meth:`reset`).
    speed : float
        Longest end-effector step per env step (m); the arm moves at most ``speed / 0.08`` m/s.

    ``phase`` is the current subtask's phase (its controller's ``Phase`` enum: :data:`PartPhase`,
    :data:`KettlePhase`), None once every subtask is done; then the arm holds still. ``tasks_done`` lists the
    subtasks whose phases have run;
    ``restarts`` counts the subtasks started again because a gripped handle slipped out of the fingers.
    """

    home_step = 0.15       # rad per step while homing between subtasks
    home_tolerance = 0.35  # rad: close enough to the start pose to begin the next subtask
    # Pairs of subtasks done one after the other without going home in between (both high, same grip).
    no_homing = {("light switch", "slide cabinet"), ("slide cabinet", "light switch")}

    def __init__(self, tasks=TARGET_TASKS, action_noise=0.0, speed=0.07):
        self.tasks = tuple(tasks)
        self.finished_steps = 0
        self.action_noise = action_noise
        self.speed = speed
        unknown = [task for task in self.tasks if task not in SUBTASKS]
        if unknown:
            raise ValueError(f"unknown kitchen subtask(s) {unknown}; choose from {sorted(SUBTASKS)}")
        self.kinematics = KitchenKinematics()
        self.start_episode(np.random.default_rng(0))

    def __repr__(self):
        return f"KitchenDemonstrator(tasks={list(self.tasks)}, action_noise={self.action_noise})"

    def start_episode(self, rng):
        """Start a new episode; ``rng`` (numpy Generator) draws the action noise."""
        self.rng = rng
        self.task_index, self.phase_steps, self.memory = 0, 0, {}
        self.phase = self._first_phase()
        self.rest = None
        self.hold = None
        self.homing, self.homing_steps = False, 0
        self.finished_steps = 0
        self.restarts = 0  # subtasks started again after a slip, this episode
        self.fingers_before = np.full(2, np.nan)  # finger openings (m) one step ago: their speed is not observed

    @property
    def tasks_done(self):
        return list(self.tasks[:self.task_index])

    def _first_phase(self):
        """The first phase of the current subtask's controller (None once every subtask is done)."""
        if self.task_index < len(self.tasks):
            return SUBTASKS[self.tasks[self.task_index]].Phase(0)
        return None

    def __call__(self, observation):
        observation = np.asarray(observation, dtype=np.float64)
        qpos = object_qpos(observation)
        kin = self.kinematics
        if self.rest is None:
            self.rest = qpos[:7].copy()
        finger_speed = float(np.abs(qpos[7:9] - self.fingers_before).max()) / DT  # m/s; NaN on the first step
        self.fingers_before = qpos[7:9].copy()
        self.phase_steps += 1
        if self.homing:  # between subtasks: back to the start pose in joint space
            self.homing_steps += 1
            gap = self.rest - qpos[:7]
            if np.abs(gap).max() < self.home_tolerance or self.homing_steps > 25:
                self.homing = False
            else:
                joint_targets = np.empty(9)
                joint_targets[:7] = qpos[:7] + np.clip(1.5 * gap, -self.home_step, self.home_step)
                joint_targets[7:] = OPEN
                return self._act(observation, joint_targets)
        if self.task_index < len(self.tasks):
            task = self.tasks[self.task_index]
            self.memory["finger_speed"] = finger_speed
            controller = SUBTASKS[task]
            target, axes, fingers, done = controller.plan(kin, qpos, self.phase, self.phase_steps, self.memory)
            if done is AGAIN:
                self.phase, self.phase_steps, self.memory = self._first_phase(), 0, {}
                self.restarts += 1
            elif done:
                self.phase_steps = 0
                if self.phase < max(controller.Phase):
                    self.phase = controller.Phase(self.phase + 1)
                else:  # the subtask's last phase is over: on to the next subtask
                    self.task_index, self.memory = self.task_index + 1, {}
                    self.phase = self._first_phase()
                    self.homing = (self.task_index < len(self.tasks)
                                   and (task, self.tasks[self.task_index]) not in self.no_homing)
                    self.homing_steps = 0
            self.hold = None
        else:  # all done: hold where we are
            self.finished_steps += 1
            if self.hold is None:
                self.hold = kin.ee(qpos)[0]
            target, axes, fingers = self.hold, None, OPEN
        joint_targets = np.empty(9)
        joint_targets[:7] = kin.ik_step(qpos, target, axes=axes, max_step=self.speed, rest=self.rest)
        joint_targets[7:] = fingers
        return self._act(observation, joint_targets)

    def _act(self, observation, joint_targets):
        action = self.kinematics.to_action(observation, joint_targets)
        # Fingers bang-bang: full speed open or closed (the env clips their targets to [0, 0.04] m), so the
        # data show a clear open/close signal instead of small proportional actions.
        action[7:] = np.where(joint_targets[7:] >= OPEN, 1.0, -1.0)
        if self.action_noise > 0:
            action = np.clip(action + self.rng.normal(0.0, self.action_noise, action.shape), -1.0, 1.0)
        return action.astype(np.float32)


def run_episode(demonstrator, seed, env=None, render=False, max_steps=EPISODE_STEPS, tasks_to_complete=None):
    """One seeded episode; returns (tasks completed in order of completion, steps, frames).

    The episode ends at the env's end, after ``max_steps``, or one step after the demonstrator has nothing left to do.
    """
    from ..rollout import run_episode as run

    own = env is None
    if own:
        env = gym.make(ENV_ID, render_mode="rgb_array" if render else None, max_episode_steps=max_steps,
                       **({} if tasks_to_complete is None else {"tasks_to_complete": tasks_to_complete}))
    episode = run(demonstrator, env, seed, rng=np.random.default_rng(seed), max_steps=max_steps,
                  until=lambda: demonstrator.finished_steps > 1,
                  on_step=(lambda e: e.render()) if render else None)
    if own:
        env.close()
    done_order = []
    for observation in episode.observations[1:]:
        done_order += [task for task in completed_tasks(observation) if task not in done_order]
    return done_order, len(episode), episode.extras[1:]


def measure_demonstrator(tasks, episodes=20, seed=0, action_noise=0.0, max_steps=EPISODE_STEPS):
    """Success rate of the chain ``tasks`` over seeded episodes: share of episodes completing all of them.

    Returns
    -------
    dict with ``success_rate``, ``per_task`` (share of episodes completing each task) and ``mean_steps``.
    """
    demonstrator = KitchenDemonstrator(tasks, action_noise=action_noise)
    env = gym.make(ENV_ID, max_episode_steps=max_steps, tasks_to_complete=list(ALL_TASKS))
    results = [run_episode(demonstrator, seed + i, env=env, max_steps=max_steps) for i in range(episodes)]
    env.close()
    per_task = {task: float(np.mean([task in done for done, _, _ in results])) for task in tasks}
    success = float(np.mean([all(task in done for task in tasks) for done, _, _ in results]))
    return dict(success_rate=success, per_task=per_task, mean_steps=float(np.mean([s for _, s, _ in results])))


# ----------------------------------------------------------------------------- datasets

# DART-style data (Laskey et al. 2017): the arm is driven with perturbed actions, but the *clean* action the
# demonstrator gives for the state actually reached is recorded, so the data show how to come back to the path.
PERTURBATION_STD = (0.0, 0.15)  # per-episode std of the perturbation, drawn uniformly in this range (action units)
PERTURBATION_CORRELATION = 0.7  # AR(1) coefficient from step to step: drifts last a few steps, like a policy's bias
OTHER_TASKS = ("bottom burner", "top burner", "hinge cabinet")  # subtasks outside the target set (all that work)
# (version, kind) -> (episodes in full and quick mode, the env whose reward counts the targets, the target set).
# Version 1's mixed sets use D4RL's kitchen-mixed-v0 target set; its other subtasks are the rest of ALL_TASKS.
KINDS = {
    (0, "complete"): ((100, 2), ENV_ID, TARGET_TASKS),
    (0, "partial"): ((100, 4), ENV_ID, TARGET_TASKS),
    (0, "mixed"): ((100, 4), ENV_ID, TARGET_TASKS),
    (1, "complete"): ((100, 2), ENV_ID, TARGET_TASKS),
    (1, "mixed"): ((100, 4), MIXED_ENV_ID, MIXED_TARGET_TASKS),
    (1, "mixed-shuffled"): ((100, 4), MIXED_ENV_ID, MIXED_TARGET_TASKS),
    (1, "mixed-400"): ((400, 4), MIXED_ENV_ID, MIXED_TARGET_TASKS),
}
# Sets whose demonstrations do their subtasks in the kitchen's fixed order (the order of ALL_TASKS).
FIXED_ORDER = {(1, "mixed"), (1, "mixed-400")}
# Sets recorded in an env that does not terminate when the last target is done, so every episode keeps its
# tail of steps after it (return-to-go 0). In complete-v0 every episode ends on the completing step, so its
# smallest return-to-go is 1 and RWDTP's min-max scaling gives every last-subtask step weight 0.
KEEP_TAIL = {(1, "complete")}


def perturbation_step(noise, rng, std, correlation=PERTURBATION_CORRELATION):
    """Next value of the AR(1) perturbation on the 7 arm joints (action units, shape (9,); fingers get none).

    ``noise_t = c noise_{t-1} + sqrt(1 - c^2) N(0, std^2)``: stationary std ``std``, drifts of about
    ``1 / (1 - c)`` steps.
    """
    fresh = np.zeros(9)
    fresh[:7] = rng.normal(0.0, std, 7)
    return correlation * noise + np.sqrt(1.0 - correlation**2) * fresh


def task_orders(kind, rng, version=0):
    """The subtask order of one demonstration of dataset ``dtp/kitchen/<kind>-v<version>``.

    Version 0 (target set ``TARGET_TASKS``, others ``OTHER_TASKS``):

    * complete: the four targets in D4RL's order.
    * partial: half the demonstrations do the four targets, the others three targets and one of ``OTHER_TASKS``.
    * mixed: three targets and one of ``OTHER_TASKS``, in a random order; never the whole target set.

    Version 1:

    * complete: as in version 0 (``TARGET_TASKS`` in D4RL's order); the episodes keep their tail (``KEEP_TAIL``).
    * mixed (D4RL's mixed target set ``MIXED_TARGET_TASKS``; others: top burner, slide cabinet, hinge cabinet):
      three targets and one other subtask, done in the kitchen's fixed order (the order of ``ALL_TASKS``:
      microwave, kettle, bottom burner, top burner, light switch, slide cabinet, hinge cabinet).
    * mixed-shuffled: the same kind of draw, in a random order.
    * mixed-400: as mixed, 400 demonstrations instead of 100 (about D4RL's 137k steps). Made from mixed's
      seed, its first 100 episodes are mixed-v1's.
    """
    if (version, kind) not in KINDS:
        raise InvalidInputError(f"no kitchen dataset {kind}-v{version}: use one of "
                         f"{', '.join(f'{k}-v{v}' for v, k in KINDS)}")
    targets_all = KINDS[version, kind][2]
    if kind == "complete" or (kind == "partial" and rng.random() < 0.5):
        return list(targets_all)
    others = OTHER_TASKS if version == 0 else tuple(t for t in ALL_TASKS if t not in targets_all)
    targets = list(rng.permutation(targets_all)[:3]) if kind != "partial" else list(
        np.array(targets_all)[np.sort(rng.permutation(4)[:3])])
    tasks = [str(task) for task in targets] + [str(rng.choice(others))]
    if kind == "partial":
        return tasks
    shuffled = [str(task) for task in rng.permutation(tasks)]
    return sorted(tasks, key=ALL_TASKS.index) if (version, kind) in FIXED_ORDER else shuffled


def record_episode(env, demonstrator, seed, index, rng, tail=5):
    """One DART episode as a Minari ``EpisodeBuffer``; it ends ``tail`` steps after the demonstrator's last subtask.

    The env steps with ``clean + perturbation`` (see :func:`perturbation_step`; std drawn per episode from
    ``PERTURBATION_STD``), the buffer stores the demonstrator's clean action for each observation.

    Returns (buffer, target tasks completed).
    """
    from ..rollout import run_episode

    demonstrator.start_episode(rng)  # here, not in run_episode: the perturbation std is drawn after it
    std = rng.uniform(*PERTURBATION_STD)
    noise = np.zeros(9)

    def perturb(action):
        nonlocal noise
        noise = perturbation_step(noise, rng, std)
        return np.clip(action + noise, -1.0, 1.0)

    episode = run_episode(demonstrator.__call__, env, seed, keep_infos=True, perturb=perturb,
                          until=lambda: demonstrator.finished_steps > tail)
    episode.truncations[-1] = not episode.terminations[-1]   # an episode we end early counts as truncated
    completed = list(episode.infos[-1]["episode_task_completions"]) if len(episode) else []
    return episode.to_buffer(index), completed


def make_episodes(kind, seed, progress=True, version=0):
    """Episodes of ``dtp/kitchen/<kind>-v<version>`` (see :func:`task_orders`); sizes follow quick mode.

    complete keeps only episodes that finished all four targets (the others are rolled again with new
    seeds); the mixed sets drop any episode that happened to finish all four. Each episode ends 5 steps after
    the demonstrator's last subtask, or earlier where the env terminates on the last target (all but
    ``KEEP_TAIL``).
    """
    from tqdm.auto import tqdm

    from ..config import pick

    episodes_full_quick, env_id, targets = KINDS[version, kind]
    n_episodes = pick(*episodes_full_quick)
    env = gym.make(env_id, **({"terminate_on_tasks_completed": False} if (version, kind) in KEEP_TAIL else {}))
    rng = np.random.default_rng(seed)
    episodes, attempt = [], 0
    with tqdm(total=n_episodes, desc=f"making dtp/kitchen/{kind}-v{version}", disable=not progress) as bar:
        while len(episodes) < n_episodes:
            tasks = task_orders(kind, rng, version)
            demonstrator = _demonstrator(tuple(tasks))
            episode, completed = record_episode(env, demonstrator, seed + attempt, len(episodes), rng)
            attempt += 1
            all_targets = all(task in completed for task in targets)
            if (kind == "complete" and not all_targets) or (kind.startswith("mixed") and all_targets):
                continue
            episodes.append(episode)
            bar.update(1)
    env.close()
    return episodes


_DEMONSTRATORS = {}


def _demonstrator(tasks):
    if tasks not in _DEMONSTRATORS:
        _DEMONSTRATORS[tasks] = KitchenDemonstrator(tasks)  # clean: record_episode perturbs
    return _DEMONSTRATORS[tasks]
