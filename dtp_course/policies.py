"""Decision tree policies for offline RL: RWDTP and RCDTP.

P. Koirala and C. Fleming, "Solving Offline Reinforcement Learning with
Decision Tree Regression", CoRL 2024. https://arxiv.org/abs/2401.11630

Both policies are a sum of K gradient-boosted trees of depth D (XGBoost,
``hist`` trees), fitted by squared error to the dataset's actions.

**RWDTP** (return-weighted), ``a = pi(s)``::

    J     = sum_n w_n * (a_n - pi(s_n))**2
    w_n   = Rtilde_n ** p,   Rtilde_n = (R_n - min R) / (max R - min R)
    R_t   = sum_{k=t..T} gamma**(k-t) * r_k          (within each episode)

``p = 0`` gives every sample weight 1: tree behaviour cloning (DTP-BC).

**RCDTP** (return-conditioned), ``a = pi(s, RTG, t)``::

    J     = sum_n (a_n - pi(s_n, RTG_n, t_n))**2
    RTG_t = sum_{k=t..T} r_k,   t = step within the episode

At run time ``reset(target_return)`` sets ``target_0``; after each step
``observe(r_t)`` does ``target_{t+1} = target_t - r_t`` and ``t += 1``.

Discrete actions (CartPole) are fitted as a classification with the same
features and weights; continuous actions use one multi-output regressor and
are clipped to the action space.
"""

import numpy as np

from .errors import InvalidInputError
from .returns import discounted_returns, return_weights, returns_to_go
from .tree_policy import FLOAT32_MAX, TreePolicy, _check_real, _finite_column, _float_array, load_policy

__all__ = ["RWDTP", "RCDTP", "rwdtp_weights", "rcdtp_features", "load_policy"]


# ----------------------------------------------------------------------------- the data steps

def rwdtp_weights(rewards, episode_starts, gamma, p):
    """RWDTP sample weights ``w_n = Rtilde_n ** p``.

    Parameters
    ----------
    rewards : ndarray of shape (n_steps,)
    episode_starts : ndarray of bool, shape (n_steps,)
    gamma : float in (0, 1]
    p : float >= 0

    Returns
    -------
    ndarray of shape (n_steps,), values in [0, 1]
    """
    return return_weights(discounted_returns(rewards, episode_starts, gamma), p)


def rcdtp_features(observations, returns_to_go, timesteps):
    """RCDTP features: the state, then the return-to-go, then the timestep.

    Parameters
    ----------
    observations : ndarray of shape (n, obs_dim)
    returns_to_go : ndarray of shape (n,)
    timesteps : ndarray of shape (n,)

    Returns
    -------
    ndarray of float32, shape (n, obs_dim + 2); a return-to-go beyond float32's range becomes inf (RCDTP.fit
    refuses it with a clear error, so the cast does not warn)
    """
    with np.errstate(over="ignore"):
        return np.column_stack([observations, returns_to_go, timesteps]).astype(np.float32)


# ----------------------------------------------------------------------------- the policies

class RWDTP(TreePolicy):
    """Return-weighted decision tree policy, ``a = pi(s)``.

    Parameters
    ----------
    gamma : float in (0, 1], discount of the return ``R_t``.
    p : float >= 0, power on the min-max scaled return; 0 is behaviour cloning.
    n_estimators : int, number of trees K.
    max_depth : int, depth D of each tree.
    seed : int >= 0, XGBoost's random state.
    verbose : bool, show a progress bar while fitting.
    **xgb_params : XGBoost parameters passed to ``xgboost.XGBRegressor`` / ``XGBClassifier``
        (``max_bin=64``, ``subsample=0.8``, ...).

    Attributes
    ----------
    model_ : the fitted XGBoost estimator.
    feature_names_ : tuple of str, the observation entries.
    feature_importances_ : ndarray of shape (obs_dim,), XGBoost's gain importance (the mean gain of the splits
        on each feature, normalised to sum to 1).
    fit_time_ : float, wall-clock seconds of the XGBoost fit.
    classes_ : ndarray of the action labels (discrete actions), else None.
    env_id_, dataset_id_ : where the training data came from.
    """

    def __init__(self, *, gamma=1.0, p=1.0, n_estimators=100, max_depth=11, seed=0, verbose=True,
                 **xgb_params):
        self.gamma = gamma
        self.p = p
        self.n_estimators = n_estimators
        self.max_depth = max_depth
        self.seed = seed
        self.verbose = verbose
        self.xgb_params = xgb_params

    def _check_params(self):
        super()._check_params()
        _check_real(self.gamma, "gamma")
        _check_real(self.p, "p")
        if not 0.0 < self.gamma <= 1.0:
            raise InvalidInputError(f"gamma must be in (0, 1] (got {self.gamma}); 1 is the undiscounted return")
        if self.p < 0:
            raise InvalidInputError(f"p must be >= 0 (got {self.p}); p = 0 is behaviour cloning")

    def fit(self, dataset):
        """Fit to an :class:`~dtp_course.dataset.OfflineDataset`; returns ``self``."""
        self._check_params()
        self._check_dataset(dataset)
        weights = rwdtp_weights(dataset.rewards, dataset.episode_starts, self.gamma, self.p)
        if not np.isfinite(weights).all():
            raise InvalidInputError(f"the returns of {dataset.dataset_id!r} overflow (rewards up to "
                                    f"{np.abs(dataset.rewards).max():g}); rescale the rewards before fitting")
        self._fit_trees(dataset, dataset.observations, weights)
        return self

    def predict(self, observations):
        """Actions for a batch of observations.

        Parameters
        ----------
        observations : ndarray of shape (n, obs_dim)

        Returns
        -------
        ndarray of shape (n,) int64 (discrete) or (n, act_dim) float32
        """
        self._check_fitted()
        batch, _ = self._check_observations(observations)
        return self._actions(batch)

    def act(self, observation):
        """Action for one observation of shape (obs_dim,), or a batch of shape (n, obs_dim)."""
        self._check_fitted()
        batch, single = self._check_observations(observation)
        actions = self._actions(batch, flat=self.flat_trees_)
        return actions[0] if single else actions


class RCDTP(TreePolicy):
    """Return-conditioned decision tree policy, ``a = pi(s, RTG, t)``.

    Parameters
    ----------
    n_estimators : int, number of trees K.
    max_depth : int, depth D of each tree.
    seed : int >= 0, XGBoost's random state.
    verbose : bool, show a progress bar while fitting.
    **xgb_params : XGBoost parameters passed to ``xgboost.XGBRegressor`` / ``XGBClassifier``.

    Attributes
    ----------
    model_, feature_names_, feature_importances_, fit_time_, classes_, env_id_ : as for RWDTP;
        the features are the observation entries, ``return-to-go`` and ``timestep``.
    max_return_ : float, highest episode return in the data: the default target.

    Run-time state (set by ``reset``, advanced by ``observe``)
    ---------------------------------------------------------
    target_return : ndarray of shape (n_envs,), return still wanted.
    timestep : ndarray of shape (n_envs,), steps taken in this episode.
    """

    _extra_feature_names = ("return-to-go", "timestep")
    _extra_fitted = (("max_return_", float, float),)

    def __init__(self, *, n_estimators=1000, max_depth=6, seed=0, verbose=True, **xgb_params):
        self.n_estimators = n_estimators
        self.max_depth = max_depth
        self.seed = seed
        self.verbose = verbose
        self.xgb_params = xgb_params

    def fit(self, dataset):
        """Fit to an :class:`~dtp_course.dataset.OfflineDataset`; returns ``self``."""
        self._check_params()
        self._check_dataset(dataset)
        rtg = returns_to_go(dataset.rewards, dataset.episode_starts)
        features = rcdtp_features(dataset.observations, rtg, dataset.timesteps)
        if not np.isfinite(features[:, -2]).all():  # float32 features: returns beyond 3e38 overflow
            raise InvalidInputError(f"the returns-to-go of {dataset.dataset_id!r} overflow (rewards up to "
                                    f"{np.abs(dataset.rewards).max():g}); rescale the rewards before fitting")
        self._fit_trees(dataset, features, weights=None)
        self.max_return_ = float(dataset.episode_returns().max())
        return self

    def predict(self, observations, returns_to_go, timesteps):
        """Actions for a batch of (state, return-to-go, timestep).

        Parameters
        ----------
        observations : ndarray of shape (n, obs_dim)
        returns_to_go : float or ndarray of shape (n,), finite
        timesteps : int or ndarray of shape (n,), >= 0
        """
        self._check_fitted()
        batch, _ = self._check_observations(observations)
        rtg = _finite_column(returns_to_go, len(batch), "returns_to_go")
        steps = _finite_column(timesteps, len(batch), "timesteps")
        if (steps < 0).any():
            raise InvalidInputError("timesteps must be >= 0: the step index within the episode")
        return self._actions(rcdtp_features(batch, rtg, steps))

    def reset(self, target_return=None):
        """Start episode(s): ``target_0 = target_return``, ``t = 0``. Returns ``self``.

        Parameters
        ----------
        target_return : float, or ndarray of shape (n_envs,) for side-by-side
            episodes; finite and within the float32 range (the trees read float32). Default: ``max_return_``, the best return in the data.
            On expert data that best return can be a lucky outlier the policy
            cannot repeat; the experiment grids set a start-target rule of their
            own (:mod:`dtp_course.experiments`).
        """
        self._check_fitted()
        target = self.max_return_ if target_return is None else target_return
        target = _float_array(target, "target_return", np.float64)
        if target.ndim > 1:
            raise InvalidInputError(f"target_return must be a number or a 1-D array, one per environment "
                                    f"(got shape {target.shape})")
        target = target.reshape(-1)
        if target.size == 0 or not np.isfinite(target).all():
            raise InvalidInputError(f"target_return must be a finite number or an array of them (got {target_return!r})")
        if (np.abs(target) > FLOAT32_MAX).any():  # the trees read float32 features: it would become inf
            raise InvalidInputError(f"target_return must lie within +-{FLOAT32_MAX:.3g} (got {target_return!r})")
        self.target_return = target
        self.timestep = np.zeros(self.target_return.shape, dtype=np.int64)
        return self

    def act(self, observation):
        """Action for the current target and timestep; shape (obs_dim,) or (n_envs, obs_dim)."""
        self._check_fitted()
        if not hasattr(self, "target_return"):
            self.reset()
        batch, single = self._check_observations(observation)
        if len(batch) != len(self.target_return):
            raise InvalidInputError(
                f"got {len(batch)} observations but reset() set {len(self.target_return)} targets; "
                "call reset(target_return) with one target per environment"
            )
        features = rcdtp_features(batch, self.target_return, self.timestep)
        actions = self._actions(features, flat=self.flat_trees_)
        return actions[0] if single else actions

    def observe(self, reward):
        """``target_{t+1} = target_t - r_t`` and ``t += 1``; ``reward`` float or shape (n_envs,), finite."""
        if not hasattr(self, "target_return"):
            raise InvalidInputError("observe() before reset(): call reset(target_return) at the episode's start")
        reward = _float_array(reward, "reward", np.float64)
        if reward.shape not in ((), self.target_return.shape):
            raise InvalidInputError(f"reward must be a number or an array of shape {self.target_return.shape}, one "
                                    f"per environment reset() started (got shape {reward.shape})")
        if not np.isfinite(reward).all():
            raise InvalidInputError(f"reward must be finite (got {reward})")
        self.target_return = self.target_return - reward
        self.timestep = self.timestep + 1
