"""A tree policy guided by an offline critic (the paper's appendix: DTP + IQL).

At every step the tree policy proposes its action ``a``; ``n_samples`` actions
are drawn around it and the critic picks the one it values most::

    a_i  = clip(a + std * eps_i, low, high),   eps_i ~ N(0, I),  i = 1..N
    pick = argmax_i Q(s, a_i)

With N = 10 and std = 0.2 (the paper's settings) the tree keeps the policy close
to the data while the critic, trained by d3rlpy's IQL on the same dataset,
nudges it towards higher value.
"""

import numpy as np

from .errors import InvalidInputError


class CriticGuided:
    """Wrap a tree policy with a critic that chooses among actions sampled around it.

    Parameters
    ----------
    policy : RWDTP, RCDTP or anything with ``reset``, ``act``, ``observe``
        and continuous actions.
    critic : D3RLPolicy whose ``algo_`` has ``predict_value(observations, actions)``
        (IQL, CQL, TD3+BC from :func:`dtp_course.baselines.train_baseline`).
    n_samples : int, actions drawn per step (N).
    std : float, standard deviation of the Gaussian around the tree's action.
    seed : int, seeds the sampling.
    """

    def __init__(self, policy, critic, n_samples=10, std=0.2, seed=0):
        if n_samples < 1 or std < 0:
            raise InvalidInputError(f"need n_samples >= 1 and std >= 0 (got {n_samples}, {std})")
        space = getattr(policy, "action_space_", None)
        if space is None or not hasattr(space, "low"):
            raise InvalidInputError("CriticGuided needs a fitted policy with a continuous (Box) action space")
        self.policy, self.critic = policy, critic
        self.n_samples, self.std, self.seed = n_samples, std, seed
        self.low, self.high = space.low, space.high
        self._rng = np.random.default_rng(seed)

    def __getattr__(self, name):  # reference scores, env id, max_return_, ... come from the policy
        if name == "policy":
            raise AttributeError(name)
        return getattr(self.policy, name)

    def reset(self, target_return=None):
        self._rng = np.random.default_rng(self.seed)
        self.policy.reset(target_return)
        return self

    def act(self, observation):
        """Action of shape (act_dim,) for one observation, or (n, act_dim) for a batch."""
        batch = np.asarray(observation, dtype=np.float32)
        single = batch.ndim == 1
        batch = batch[None] if single else batch
        proposal = np.asarray(self.policy.act(batch), dtype=np.float32)          # (n, d)
        noise = self._rng.normal(size=(len(batch), self.n_samples, proposal.shape[1]))
        candidates = np.clip(proposal[:, None, :] + self.std * noise, self.low, self.high).astype(np.float32)
        states = np.repeat(batch, self.n_samples, axis=0)                       # (n * N, obs_dim)
        values = self.critic.algo_.predict_value(states, candidates.reshape(len(states), -1))
        best = values.reshape(len(batch), self.n_samples).argmax(axis=1)
        actions = candidates[np.arange(len(batch)), best]
        return actions[0] if single else actions

    def observe(self, reward):
        self.policy.observe(reward)
