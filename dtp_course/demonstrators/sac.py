"""Soft Actor-Critic (SAC) for the MuJoCo locomotion demonstrators, in JAX.

T. Haarnoja, A. Zhou, K. Hartikainen, et al., "Soft Actor-Critic Algorithms and
Applications", 2018 (https://arxiv.org/abs/1812.05905): the variant D4RL's
locomotion policies were trained with (twin critics, automatic temperature).

Per step ``t`` the agent acts ``a_t ~ pi(.|s_t)`` (a tanh-squashed Gaussian),
stores ``(s_t, a_t, r_t, s_{t+1}, terminated_t)`` in its replay buffer and,
every ``train_every`` steps, runs ``train_every`` gradient updates, each on a
batch of 256 transitions drawn uniformly from the buffer:

* critics:  ``y = r + gamma (1 - d) (min_j Qbar_j(s', a') - alpha log pi(a'|s'))``,
  ``a' ~ pi(.|s')``, loss ``sum_j (Q_j(s, a) - y)^2``;
* actor:    ``alpha log pi(a|s) - min_j Q_j(s, a)``, ``a ~ pi(.|s)`` (reparameterised);
* alpha:    ``-log alpha (log pi(a|s) + target_entropy)``, ``target_entropy = -act_dim``;
* targets:  ``Qbar <- tau Q + (1 - tau) Qbar``.

Why JAX and not torch or d3rlpy's online SAC: one update (batch 256, two
256-unit hidden layers) costs 21-26 ms in torch on these 2-core machines and
about 13 ms under ``jax.jit`` (``benchmarks/sac_update.py`` prints both), and
jitting ``train_every`` updates into one ``lax.scan`` removes most of the
per-call overhead. The MLP is three lines of ``jnp`` (no flax) so that a
checkpoint is a plain dict of arrays.

Everything that decides the run is in the checkpoint: network and optimizer
state, the JAX key, the numpy generator that draws batches, the replay buffer
and the counters. Episodes start from ``env.reset(seed=seed + episode)``, and
checkpoints are written at episode ends, so a resumed run continues exactly as
an uninterrupted one would (``tests/test_sac.py`` checks this on a tiny
budget). Runs are single-threaded (XLA's Eigen pool off) for that reason too.
"""

import os

# One thread, set before jax is imported: two jobs share two cores, and the result must not depend on threading.
os.environ.setdefault("XLA_FLAGS", "--xla_cpu_multi_thread_eigen=false intra_op_parallelism_threads=1")

import csv  # noqa: E402
import json  # noqa: E402
import time  # noqa: E402
from dataclasses import asdict, dataclass  # noqa: E402
from pathlib import Path  # noqa: E402

import numpy as np  # noqa: E402

from ..atomic import atomic_target  # noqa: E402
from ..errors import CorruptFileError, DTPError  # noqa: E402

LOG_STD_MIN, LOG_STD_MAX = -5.0, 2.0
CHECKPOINT_VERSION = 1


@dataclass(frozen=True)
class SACConfig:
    hidden: int = 256                # units in each of the two hidden layers (actor and both critics)
    total_steps: int = 1_000_000     # env steps of training
    random_steps: int = 10_000       # uniformly random actions before the policy acts (filled into the buffer)
    train_every: int = 50            # env steps between update bursts; each burst runs this many updates
    batch_size: int = 256
    gamma: float = 0.99              # discount of the critic's target
    tau: float = 0.005               # Polyak rate of the target critics
    actor_lr: float = 3e-4
    critic_lr: float = 3e-4
    alpha_lr: float = 3e-4
    episode_steps: int = 1000        # time limit of a training episode (as gymnasium's)
    eval_every: int = 10_000         # env steps between evaluations of the deterministic policy
    eval_episodes: int = 5
    checkpoint_every: int = 25_000   # env steps between checkpoints (written at the next episode end)


# ---------------------------------------------------------------------------
# Networks: plain dicts of arrays
# ---------------------------------------------------------------------------

def _init_mlp(key, sizes):
    import jax

    layers = []
    for fan_in, fan_out in zip(sizes[:-1], sizes[1:]):
        key, sub = jax.random.split(key)
        bound = 1.0 / np.sqrt(fan_in)   # torch.nn.Linear's default, as CleanRL's SAC uses
        w = jax.random.uniform(sub, (fan_in, fan_out), minval=-bound, maxval=bound)
        key, sub = jax.random.split(key)
        b = jax.random.uniform(sub, (fan_out,), minval=-bound, maxval=bound)
        layers.append({"w": w, "b": b})
    return layers


def _mlp(layers, x):
    import jax.numpy as jnp

    for layer in layers[:-1]:
        x = jnp.maximum(x @ layer["w"] + layer["b"], 0.0)
    return x @ layers[-1]["w"] + layers[-1]["b"]


def _actor_dist(actor, obs):
    import jax.numpy as jnp

    out = _mlp(actor, obs)
    mean, log_std = jnp.split(out, 2, axis=-1)
    log_std = LOG_STD_MIN + 0.5 * (LOG_STD_MAX - LOG_STD_MIN) * (jnp.tanh(log_std) + 1.0)
    return mean, log_std


def _sample_action(actor, obs, key):
    """Tanh-squashed Gaussian sample in [-1, 1] and its log-probability."""
    import jax
    import jax.numpy as jnp

    mean, log_std = _actor_dist(actor, obs)
    std = jnp.exp(log_std)
    noise = jax.random.normal(key, mean.shape)
    pre_tanh = mean + std * noise
    action = jnp.tanh(pre_tanh)
    log_prob = (-0.5 * noise ** 2 - log_std - 0.5 * jnp.log(2 * jnp.pi)).sum(-1)
    log_prob -= jnp.log(1.0 - action ** 2 + 1e-6).sum(-1)
    return action, log_prob


def _q_values(critics, obs, action):
    """Both critics at once; critics' arrays carry a leading axis of 2. Returns shape (2, batch)."""
    import jax
    import jax.numpy as jnp

    x = jnp.concatenate([obs, action], axis=-1)
    return jax.vmap(lambda c: _mlp(c, x)[..., 0])(critics)


def numpy_actor_action(actor, obs, noise=None):
    """The actor's action for one observation in plain numpy (no JAX needed to make datasets).

    Parameters
    ----------
    actor : list of {"w", "b"} dicts of ndarrays
    obs : ndarray of shape (obs_dim,)
    noise : ndarray of shape (act_dim,) or None
        Standard normal draws: ``tanh(mean + std * noise)``, the policy's own
        sampling; None gives the deterministic ``tanh(mean)``.

    Returns
    -------
    ndarray of shape (act_dim,), in [-1, 1] (the locomotion action bounds).
    """
    x = np.asarray(obs, dtype=np.float64)
    for layer in actor[:-1]:
        x = np.maximum(x @ layer["w"] + layer["b"], 0.0)
    out = x @ actor[-1]["w"] + actor[-1]["b"]
    mean, log_std = np.split(out, 2, axis=-1)
    if noise is None:
        return np.tanh(mean).astype(np.float32)
    log_std = LOG_STD_MIN + 0.5 * (LOG_STD_MAX - LOG_STD_MIN) * (np.tanh(log_std) + 1.0)
    return np.tanh(mean + np.exp(log_std) * noise).astype(np.float32)


# ---------------------------------------------------------------------------
# The learner
# ---------------------------------------------------------------------------

def _optimizers(config):
    import optax

    return (optax.adam(config.actor_lr), optax.adam(config.critic_lr), optax.adam(config.alpha_lr))


def init_state(config, obs_dim, act_dim, seed):
    """Networks, target critics, temperature and optimizer states for a new run."""
    import jax
    import jax.numpy as jnp

    key = jax.random.PRNGKey(seed)
    key, k_actor, k_c1, k_c2 = jax.random.split(key, 4)
    h = config.hidden
    actor = _init_mlp(k_actor, [obs_dim, h, h, 2 * act_dim])
    critics = jax.tree.map(lambda a, b: jnp.stack([a, b]),
                           _init_mlp(k_c1, [obs_dim + act_dim, h, h, 1]),
                           _init_mlp(k_c2, [obs_dim + act_dim, h, h, 1]))
    log_alpha = jnp.zeros(())
    actor_opt, critic_opt, alpha_opt = _optimizers(config)
    return {"actor": actor, "critics": critics, "target_critics": critics, "log_alpha": log_alpha,
            "actor_opt": actor_opt.init(actor), "critic_opt": critic_opt.init(critics),
            "alpha_opt": alpha_opt.init(log_alpha), "key": key}


def make_update(config, act_dim):
    """A jitted ``(state, batches) -> (state, metrics)`` running one update per leading row of ``batches``."""
    import jax
    import jax.numpy as jnp
    import optax

    actor_opt, critic_opt, alpha_opt = _optimizers(config)
    target_entropy = -float(act_dim)

    def one_update(state, batch):
        obs, action, reward, next_obs, terminated = batch
        key, k_next, k_pi = jax.random.split(state["key"], 3)
        alpha = jnp.exp(state["log_alpha"])

        next_action, next_log_prob = _sample_action(state["actor"], next_obs, k_next)
        next_q = _q_values(state["target_critics"], next_obs, next_action).min(0) - alpha * next_log_prob
        target = jax.lax.stop_gradient(reward + config.gamma * (1.0 - terminated) * next_q)

        def critic_loss(critics):
            q = _q_values(critics, obs, action)
            return ((q - target) ** 2).mean(1).sum(), q.mean()

        (q_loss, q_mean), grads = jax.value_and_grad(critic_loss, has_aux=True)(state["critics"])
        updates, critic_opt_state = critic_opt.update(grads, state["critic_opt"])
        critics = optax.apply_updates(state["critics"], updates)

        def actor_loss(actor):
            pi_action, log_prob = _sample_action(actor, obs, k_pi)
            q = _q_values(critics, obs, pi_action).min(0)
            return (alpha * log_prob - q).mean(), log_prob.mean()

        (pi_loss, log_prob_mean), grads = jax.value_and_grad(actor_loss, has_aux=True)(state["actor"])
        updates, actor_opt_state = actor_opt.update(grads, state["actor_opt"])
        actor = optax.apply_updates(state["actor"], updates)

        def alpha_loss(log_alpha):
            return -log_alpha * jax.lax.stop_gradient(log_prob_mean + target_entropy)

        grad = jax.grad(alpha_loss)(state["log_alpha"])
        updates, alpha_opt_state = alpha_opt.update(grad, state["alpha_opt"])
        log_alpha = optax.apply_updates(state["log_alpha"], updates)

        target_critics = jax.tree.map(lambda t, c: (1 - config.tau) * t + config.tau * c,
                                      state["target_critics"], critics)
        new_state = {"actor": actor, "critics": critics, "target_critics": target_critics, "log_alpha": log_alpha,
                     "actor_opt": actor_opt_state, "critic_opt": critic_opt_state, "alpha_opt": alpha_opt_state,
                     "key": key}
        return new_state, jnp.stack([q_loss, pi_loss, alpha, q_mean])

    @jax.jit
    def update(state, batches):
        state, metrics = jax.lax.scan(one_update, state, batches)
        return state, metrics.mean(0)

    return update


def make_act():
    """A jitted ``(actor, obs, key) -> (action, key)`` drawing one exploratory action."""
    import jax

    @jax.jit
    def act(actor, obs, key):
        key, sub = jax.random.split(key)
        action, _ = _sample_action(actor, obs[None], sub)
        return action[0], key

    return act


# ---------------------------------------------------------------------------
# Replay buffer and checkpoints
# ---------------------------------------------------------------------------

class ReplayBuffer:
    """Every transition of the run, in order (capacity = the run's length, nothing is overwritten).

    Attributes
    ----------
    observations, next_observations : ndarray of shape (capacity, obs_dim), float32
    actions : ndarray of shape (capacity, act_dim), float32, in [-1, 1] as taken
    rewards : ndarray of shape (capacity,), float32
    terminated, truncated : ndarray of shape (capacity,), bool
    size : int, transitions stored so far
    """

    FIELDS = ("observations", "actions", "rewards", "next_observations", "terminated", "truncated")

    def __init__(self, capacity, obs_dim, act_dim):
        self.observations = np.zeros((capacity, obs_dim), np.float32)
        self.next_observations = np.zeros((capacity, obs_dim), np.float32)
        self.actions = np.zeros((capacity, act_dim), np.float32)
        self.rewards = np.zeros(capacity, np.float32)
        self.terminated = np.zeros(capacity, bool)
        self.truncated = np.zeros(capacity, bool)
        self.size = 0

    def add(self, obs, action, reward, next_obs, terminated, truncated):
        i = self.size
        self.observations[i], self.actions[i], self.rewards[i] = obs, action, reward
        self.next_observations[i], self.terminated[i], self.truncated[i] = next_obs, terminated, truncated
        self.size += 1

    def sample(self, rng, n_batches, batch_size):
        """``n_batches`` batches of uniformly drawn transitions, as arrays with a leading axis ``n_batches``."""
        idx = rng.integers(0, self.size, size=(n_batches, batch_size))
        return (self.observations[idx], self.actions[idx], self.rewards[idx],
                self.next_observations[idx], self.terminated[idx].astype(np.float32))

    def arrays(self, stop=None):
        stop = self.size if stop is None else stop
        return {name: getattr(self, name)[:stop] for name in self.FIELDS}


def _flatten(tree):
    import jax

    leaves, _ = jax.tree.flatten(tree)
    return {f"leaf_{i:03d}": np.asarray(leaf) for i, leaf in enumerate(leaves)}


def _unflatten(template, arrays):
    import jax
    import jax.numpy as jnp

    _, treedef = jax.tree.flatten(template)
    leaves = [jnp.asarray(arrays[f"leaf_{i:03d}"]) for i in range(len(arrays))]
    return jax.tree.unflatten(treedef, leaves)


def _atomic_savez(path, **arrays):
    """``np.savez`` to a temporary file beside ``path``, then ``os.replace``: an old file survives any failure."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    with atomic_target(path) as tmp, open(tmp, "wb") as f:
        np.savez(f, **arrays)
    return path


def save_checkpoint(path, *, env_id, config, seed, state, buffer, batch_rng, counters):
    meta = {"version": CHECKPOINT_VERSION, "env_id": env_id, "config": asdict(config), "seed": seed,
            "batch_rng": batch_rng.bit_generator.state, "counters": counters}
    arrays = {f"state/{k}": v for k, v in _flatten(state).items()}
    arrays.update({f"buffer/{k}": v[:buffer.size] for k, v in buffer.arrays().items()})
    arrays["meta"] = np.frombuffer(json.dumps(meta).encode(), dtype=np.uint8)
    return _atomic_savez(path, **arrays)


def load_checkpoint(path, env_id, template_state, capacity, obs_dim, act_dim, config=None):
    """Read a checkpoint written by :func:`save_checkpoint`; refuses one of another env or version."""
    try:
        with np.load(path) as data:
            meta = json.loads(bytes(data["meta"]).decode())
            state_arrays = {k[len("state/"):]: data[k] for k in data.files if k.startswith("state/")}
            buffer_arrays = {k[len("buffer/"):]: data[k] for k in data.files if k.startswith("buffer/")}
    except Exception as error:  # zip, pickle or JSON damage all mean the same to the user
        raise CorruptFileError(f"checkpoint {path} is unreadable ({type(error).__name__}: {error}); "
                               f"delete it to start the run afresh") from None
    if meta.get("version") != CHECKPOINT_VERSION:
        raise CorruptFileError(f"checkpoint {path} has version {meta.get('version')}, this code reads "
                               f"{CHECKPOINT_VERSION}; delete it to start the run afresh")
    if meta["env_id"] != env_id:
        raise DTPError(f"checkpoint {path} is a {meta['env_id']} run, not {env_id}; "
                       f"point --checkpoint-dir elsewhere or delete it")
    if config is not None:
        changed = {k: (v, meta["config"].get(k)) for k, v in asdict(config).items()
                   if k != "total_steps" and meta["config"].get(k) != v}
        if changed:
            raise DTPError(f"checkpoint {path} was trained with other settings ({changed}, new vs stored); "
                           f"resume with the stored settings or delete the checkpoint")
    buffer = ReplayBuffer(capacity, obs_dim, act_dim)
    n = len(buffer_arrays["rewards"])
    if n > capacity:
        raise DTPError(f"checkpoint {path} holds {n} steps, more than this run's {capacity}; "
                       f"raise --steps or delete the checkpoint")
    for name in ReplayBuffer.FIELDS:
        getattr(buffer, name)[:n] = buffer_arrays[name]
    buffer.size = n
    return meta, _unflatten(template_state, state_arrays), buffer


# ---------------------------------------------------------------------------
# Training loop
# ---------------------------------------------------------------------------

CURVE_FIELDS = ("step", "episodes", "eval_return_mean", "eval_return_std", "train_return_recent",
                "q_loss", "actor_loss", "alpha", "q_mean", "wall_seconds")


def evaluate_actor(env, actor, episodes, seed):
    """Mean and std of the deterministic policy's return over ``episodes`` (env seeds ``seed + i``)."""
    from ..rollout import run_episode

    returns = [run_episode(lambda obs: numpy_actor_action(actor, obs), env, seed + i).total_reward
               for i in range(episodes)]
    return float(np.mean(returns)), float(np.std(returns))


def actor_to_numpy(actor):
    return [{"w": np.asarray(layer["w"], np.float32), "b": np.asarray(layer["b"], np.float32)} for layer in actor]


def train_sac(env_id, config, seed, checkpoint_dir, progress=True, stop_after=None):
    """Train (or resume) a SAC run; returns the checkpoint directory.

    Parameters
    ----------
    env_id : str, a gymnasium id with actions in [-1, 1] (Hopper/HalfCheetah/Walker2d-v5)
    config : SACConfig
    seed : int, seeds the networks, the batch draws and every episode's ``reset``
    checkpoint_dir : path
        Holds ``checkpoint.npz`` (networks, optimizers, buffer, generators),
        ``curve.csv`` (one row per evaluation) and ``actors/step_XXXXXXX.npz``
        (the actor at every evaluation). An existing checkpoint is resumed.
    stop_after : int or None
        Stop at the first checkpoint at or after this many steps (tests use it
        to simulate an interrupted run).

    A run resumed with the ``total_steps`` it started with continues exactly. A
    *finished* run extended with a larger ``total_steps`` does not equal one
    started with that budget: the last episode was cut at the old budget.
    """
    import gymnasium as gym
    import jax
    from tqdm.auto import tqdm

    checkpoint_dir = Path(checkpoint_dir)
    env = gym.make(env_id, max_episode_steps=config.episode_steps)
    eval_env = gym.make(env_id, max_episode_steps=config.episode_steps)
    obs_dim, act_dim = env.observation_space.shape[0], env.action_space.shape[0]
    if not (np.all(env.action_space.low == -1) and np.all(env.action_space.high == 1)):
        raise DTPError(f"{env_id}'s actions are not in [-1, 1]; this SAC assumes they are")

    state = init_state(config, obs_dim, act_dim, seed)
    batch_rng = np.random.default_rng([seed, 1])
    buffer = ReplayBuffer(config.total_steps, obs_dim, act_dim)
    counters = {"step": 0, "episodes": 0, "wall_seconds": 0.0, "next_eval": config.eval_every,
                "next_checkpoint": config.checkpoint_every}
    checkpoint = checkpoint_dir / "checkpoint.npz"
    if checkpoint.exists():
        meta, state, buffer = load_checkpoint(checkpoint, env_id, state, config.total_steps, obs_dim, act_dim,
                                             config)
        batch_rng.bit_generator.state = meta["batch_rng"]
        counters = meta["counters"]
    checkpoint_dir.mkdir(parents=True, exist_ok=True)
    with atomic_target(checkpoint_dir / "config.json") as tmp:
        tmp.write_text(json.dumps({"env_id": env_id, "seed": seed, "config": asdict(config)}, indent=2) + "\n")
    update, act = make_update(config, act_dim), make_act()
    curve_path = checkpoint_dir / "curve.csv"
    rows = _read_curve(curve_path, up_to=counters["step"])
    recent_returns, metrics = list(counters.get("recent_returns", [])), np.full(4, np.nan)
    started = time.perf_counter() - counters["wall_seconds"]
    bar = tqdm(total=config.total_steps, initial=counters["step"], desc=f"SAC {env_id}", disable=not progress,
               unit="step", smoothing=0.05)
    random_rng = np.random.default_rng([seed, 2, counters["episodes"]])

    while counters["step"] < config.total_steps:
        obs, _ = env.reset(seed=seed + counters["episodes"])
        random_rng = np.random.default_rng([seed, 2, counters["episodes"]])
        episode_return, done = 0.0, False
        while not done and counters["step"] < config.total_steps:
            if counters["step"] < config.random_steps:
                action = random_rng.uniform(-1.0, 1.0, act_dim).astype(np.float32)
            else:
                action, key = act(state["actor"], obs.astype(np.float32), state["key"])
                state["key"] = key
                action = np.asarray(action)
            next_obs, reward, terminated, truncated, _ = env.step(action)
            buffer.add(obs, action, reward, next_obs, terminated, truncated)
            episode_return += float(reward)
            obs, done = next_obs, terminated or truncated
            counters["step"] += 1
            step = counters["step"]
            bar.update(1)
            if step >= config.random_steps and step % config.train_every == 0:
                batches = buffer.sample(batch_rng, config.train_every, config.batch_size)
                state, metrics = update(state, batches)
            if step >= counters["next_eval"]:
                counters["next_eval"] += config.eval_every
                actor = actor_to_numpy(state["actor"])
                mean, std = evaluate_actor(eval_env, actor, config.eval_episodes, seed=10_000_000 + seed)
                _atomic_savez(checkpoint_dir / "actors" / f"step_{step:07d}.npz", **_actor_arrays(actor))
                m = np.asarray(metrics)
                rows.append({"step": step, "episodes": counters["episodes"], "eval_return_mean": round(mean, 2),
                             "eval_return_std": round(std, 2),
                             "train_return_recent": round(float(np.mean(recent_returns[-10:])), 2)
                             if recent_returns else "",
                             "q_loss": float(m[0]), "actor_loss": float(m[1]), "alpha": float(m[2]),
                             "q_mean": float(m[3]), "wall_seconds": round(time.perf_counter() - started, 1)})
                _write_curve(curve_path, rows)
                bar.set_postfix(eval=f"{mean:.0f}")
        counters["episodes"] += 1
        recent_returns.append(episode_return)
        finished = counters["step"] >= config.total_steps
        if counters["step"] >= counters["next_checkpoint"] or finished:
            while counters["next_checkpoint"] <= counters["step"]:
                counters["next_checkpoint"] += config.checkpoint_every
            counters["wall_seconds"] = time.perf_counter() - started
            counters["recent_returns"] = recent_returns[-10:]
            save_checkpoint(checkpoint, env_id=env_id, config=config, seed=seed, state=jax.device_get(state),
                            buffer=buffer, batch_rng=batch_rng, counters=counters)
            if stop_after is not None and counters["step"] >= stop_after:
                break
    bar.close()
    env.close()
    eval_env.close()
    return checkpoint_dir


def _actor_arrays(actor):
    return {f"{i}/{name}": layer[name] for i, layer in enumerate(actor) for name in ("w", "b")}


def load_actor(path, prefix=""):
    """The actor saved by :func:`train_sac` (``actors/step_*.npz``) or a committed demonstrator file.

    ``prefix`` selects one actor of a file holding several (``"expert/"`` in ``<robot>-sac.npz``).
    """
    with np.load(path) as data:
        n = len({key[len(prefix):].split("/")[0] for key in data.files
                 if key.startswith(prefix) and key[len(prefix):][:1].isdigit()})
        return [{"w": data[f"{prefix}{i}/w"], "b": data[f"{prefix}{i}/b"]} for i in range(n)]


def _write_curve(path, rows):
    with atomic_target(path) as tmp, open(tmp, "w", newline="") as f:
        writer = csv.DictWriter(f, CURVE_FIELDS)
        writer.writeheader()
        writer.writerows(rows)


def _read_curve(path, up_to):
    if not Path(path).exists():
        return []
    with open(path, newline="") as f:
        return [row for row in csv.DictReader(f) if int(row["step"]) <= up_to]


def export_progress(checkpoint_dir, destination, name):
    """Copy the small parts of a run into the repo: its learning curve and its best evaluated actor so far.

    Writes ``<destination>/<name>-sac-curve.csv`` and ``<name>-sac-best.npz`` (the actor, a few hundred kB),
    each atomically. The checkpoint itself (networks, optimizers, replay buffer) stays where it is.

    Returns
    -------
    dict with the best row of the curve (``step``, ``eval_return_mean``) and the paths written.
    """
    import shutil

    checkpoint_dir, destination = Path(checkpoint_dir), Path(destination)
    rows = _read_curve(checkpoint_dir / "curve.csv", up_to=10**12)
    if not rows:
        raise DTPError(f"{checkpoint_dir} has no evaluations yet: nothing to export")
    best = max(rows, key=lambda row: float(row["eval_return_mean"]))
    destination.mkdir(parents=True, exist_ok=True)
    curve, actor = destination / f"{name}-sac-curve.csv", destination / f"{name}-sac-best.npz"
    for source, target in ((checkpoint_dir / "curve.csv", curve),
                           (checkpoint_dir / "actors" / f"step_{int(best['step']):07d}.npz", actor)):
        with atomic_target(target) as tmp:
            shutil.copyfile(source, tmp)
    return {"step": int(best["step"]), "eval_return_mean": float(best["eval_return_mean"]),
            "curve": str(curve), "actor": str(actor)}


def plot_curves(curves, path):
    """One figure of evaluation return against env steps for several runs; ``curves`` maps a name to a curve CSV."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import pandas as pd

    fig, ax = plt.subplots(figsize=(7, 4))
    for name, csv_path in curves.items():
        frame = pd.read_csv(csv_path)
        ax.plot(frame["step"] / 1e3, frame["eval_return_mean"], label=name)
        ax.fill_between(frame["step"] / 1e3, frame["eval_return_mean"] - frame["eval_return_std"],
                        frame["eval_return_mean"] + frame["eval_return_std"], alpha=0.2)
    ax.set(xlabel="env steps (thousands)", ylabel="return of the deterministic policy",
           title="SAC demonstrators: mean ± std over 5 evaluation episodes")
    ax.legend()
    fig.tight_layout()
    fig.savefig(path, dpi=100)
    plt.close(fig)
    return Path(path)
