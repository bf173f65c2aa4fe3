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

import json
from pathlib import Path

import numpy as np

from .errors import CorruptFileError, EnvironmentMismatchError, InvalidInputError, NotFittedError
from .fast_trees import FlatTrees, all_finite
from .returns import discounted_returns, return_weights, returns_to_go
from .trees import (
    fit_xgboost,
    model_from_text,
    model_to_text,
    predict_actions,
    space_from_json,
    space_to_json,
)

__all__ = ["RWDTP", "RCDTP", "rwdtp_weights", "rcdtp_features", "load_policy"]

FILE_FORMAT = "dtp-course/policy"
FILE_VERSION = 1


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
    ndarray of float32, shape (n, obs_dim + 2)
    """
    return np.column_stack([observations, returns_to_go, timesteps]).astype(np.float32)


# ----------------------------------------------------------------------------- shared plumbing

class _TreePolicy:
    """What both policies share: fitted state, checks, ``act``, save and load."""

    _extra_feature_names = ()

    def _fit_trees(self, dataset, features, weights):
        _check_positive_int(self.n_estimators, "n_estimators")
        _check_positive_int(self.max_depth, "max_depth")
        self.model_, self.fit_time_ = fit_xgboost(
            features, dataset.actions, weights, dataset.is_discrete,
            self.n_estimators, self.max_depth, self.seed, verbose=self.verbose,
            desc=f"{type(self).__name__} on {dataset.dataset_id}", **self.xgb_params,
        )
        self.action_space_ = dataset.action_space
        self.observation_dim_ = dataset.observations.shape[1]
        self.feature_names_ = tuple(dataset.observation_names) + self._extra_feature_names
        self.feature_importances_ = self.model_.feature_importances_
        self.env_id_ = dataset.env_id
        self.dataset_id_ = dataset.dataset_id
        self.ref_min_score_, self.ref_max_score_ = dataset.ref_min_score, dataset.ref_max_score
        self._flat_trees = None  # rebuilt from the new model on the next act

    def _check_fitted(self):
        if not hasattr(self, "model_"):
            name = type(self).__name__
            raise NotFittedError(
                f"This {name} instance is not fitted yet. Call 'fit' with an OfflineDataset, "
                f"or {name}.load(path), before using it."
            )

    @property
    def flat_trees_(self):
        """The fitted trees as flat arrays for fast per-step ``act`` (built on first use)."""
        self._check_fitted()
        if getattr(self, "_flat_trees", None) is None:
            self._flat_trees = FlatTrees.from_xgboost(self.model_.get_booster())
        return self._flat_trees

    def _check_observations(self, observations):
        """Return observations as float32 of shape (n, obs_dim), and whether one was given."""
        observations = np.asarray(observations, dtype=np.float32)
        single = observations.ndim == 1
        batch = observations[None] if single else observations
        if batch.ndim != 2 or batch.shape[1] != self.observation_dim_:
            raise InvalidInputError(
                f"expected an observation of shape ({self.observation_dim_},) or a batch of shape "
                f"(n, {self.observation_dim_}) for {self.env_id_}; got shape {observations.shape}"
            )
        if not all_finite(batch):
            raise InvalidInputError("observations contain NaN or inf")
        return batch, single

    def reset(self, target_return=None):
        """Start an episode (nothing to do for a memoryless policy). Returns ``self``."""
        return self

    def observe(self, reward):
        """Take the reward of the last step (nothing to do for a memoryless policy)."""

    def save(self, path):
        """Write the fitted policy to one portable JSON file at ``path``."""
        self._check_fitted()
        document = {
            "format": FILE_FORMAT,
            "format_version": FILE_VERSION,
            "class": type(self).__name__,
            "params": {k: getattr(self, k) for k in self._param_names} | {"xgb_params": self.xgb_params},
            "fitted": {
                "env_id": self.env_id_,
                "dataset_id": self.dataset_id_,
                "observation_dim": self.observation_dim_,
                "action_space": space_to_json(self.action_space_),
                "feature_names": list(self.feature_names_),
                "feature_importances": self.feature_importances_.tolist(),
                "fit_time": self.fit_time_,
                "ref_min_score": self.ref_min_score_,
                "ref_max_score": self.ref_max_score_,
                **self._extra_fitted(),
            },
            "model": model_to_text(self.model_),
        }
        Path(path).write_text(json.dumps(document))
        return Path(path)

    def _extra_fitted(self):
        return {}

    @classmethod
    def load(cls, path, env_id=None):
        """Read a policy written by :meth:`save`.

        Parameters
        ----------
        path : str or Path
        env_id : str, optional
            If given, refuse a policy trained for another environment.
        """
        policy = load_policy(path, env_id=env_id)
        if not isinstance(policy, cls):
            raise CorruptFileError(
                f"{path} holds a {type(policy).__name__}, not a {cls.__name__}; "
                f"use {type(policy).__name__}.load or dtp_course.load_policy"
            )
        return policy

    def check_env(self, env_id):
        """Raise if this policy was trained for another environment than ``env_id``."""
        self._check_fitted()
        if self.env_id_ is not None and env_id is not None and env_id != self.env_id_:
            raise EnvironmentMismatchError(
                f"this {type(self).__name__} was trained on {self.dataset_id_!r} for {self.env_id_}, "
                f"not {env_id}; train a policy on a dataset of {env_id}"
            )


def _check_positive_int(value, name):
    if not (isinstance(value, (int, np.integer)) and value >= 1):
        raise InvalidInputError(f"{name} must be a positive integer (got {value!r})")


def load_policy(path, env_id=None):
    """Read an RWDTP or RCDTP written by ``save``; see :meth:`RWDTP.load`."""
    path = Path(path)
    try:
        document = json.loads(path.read_text())
        if document.get("format") != FILE_FORMAT:
            raise ValueError(f"not a {FILE_FORMAT} file")
        cls = {"RWDTP": RWDTP, "RCDTP": RCDTP}[document["class"]]
        params, fitted = dict(document["params"]), document["fitted"]
        xgb_params = params.pop("xgb_params")
    except FileNotFoundError:
        raise
    except Exception as error:
        raise CorruptFileError(
            f"{path} is not a readable dtp-course policy file ({type(error).__name__}: {error}); "
            "it may be truncated or from another program. Re-train and save it again."
        ) from None
    policy = cls(**params, **xgb_params)
    policy.action_space_ = space_from_json(fitted["action_space"])
    policy.model_ = model_from_text(document["model"], "n" in fitted["action_space"], path)
    policy.env_id_, policy.dataset_id_ = fitted["env_id"], fitted["dataset_id"]
    policy.observation_dim_ = fitted["observation_dim"]
    policy.feature_names_ = tuple(fitted["feature_names"])
    policy.feature_importances_ = np.asarray(fitted["feature_importances"], dtype=np.float32)
    policy.fit_time_ = fitted["fit_time"]
    policy.ref_min_score_, policy.ref_max_score_ = fitted["ref_min_score"], fitted["ref_max_score"]
    if cls is RCDTP:
        policy.max_return_ = fitted["max_return"]
    if env_id is not None:
        policy.check_env(env_id)
    return policy


# ----------------------------------------------------------------------------- the policies

class RWDTP(_TreePolicy):
    """Return-weighted decision tree policy, ``a = pi(s)``.

    Parameters
    ----------
    gamma : float in (0, 1], discount of the return ``R_t``.
    p : float >= 0, power on the min-max scaled return; 0 is behaviour cloning.
    n_estimators : int, number of trees K.
    max_depth : int, depth D of each tree.
    seed : int, XGBoost's random state.
    verbose : bool, show a progress bar while fitting.
    **xgb_params : passed to ``xgboost.XGBRegressor`` / ``XGBClassifier``.

    Attributes
    ----------
    model_ : the fitted XGBoost estimator.
    feature_names_ : tuple of str, the observation entries.
    feature_importances_ : ndarray of shape (obs_dim,), XGBoost's gain importance.
    fit_time_ : float, wall-clock seconds of the XGBoost fit.
    env_id_, dataset_id_ : where the training data came from.
    """

    _param_names = ("gamma", "p", "n_estimators", "max_depth", "seed", "verbose")

    def __init__(self, *, gamma=1.0, p=1.0, n_estimators=100, max_depth=11, seed=0, verbose=True,
                 **xgb_params):
        self.gamma = gamma
        self.p = p
        self.n_estimators = n_estimators
        self.max_depth = max_depth
        self.seed = seed
        self.verbose = verbose
        self.xgb_params = xgb_params

    def fit(self, dataset):
        """Fit to an :class:`~dtp_course.data.OfflineDataset`; returns ``self``."""
        if not 0.0 < self.gamma <= 1.0:
            raise InvalidInputError(f"gamma must be in (0, 1] (got {self.gamma}); 1 is the undiscounted return")
        if self.p < 0:
            raise InvalidInputError(f"p must be >= 0 (got {self.p}); p = 0 is behaviour cloning")
        weights = rwdtp_weights(dataset.rewards, dataset.episode_starts, self.gamma, self.p)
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
        return predict_actions(self.model_, batch, self.action_space_)

    def act(self, observation):
        """Action for one observation of shape (obs_dim,), or a batch of shape (n, obs_dim)."""
        self._check_fitted()
        batch, single = self._check_observations(observation)
        actions = predict_actions(self.model_, batch, self.action_space_, flat=self.flat_trees_)
        return actions[0] if single else actions


class RCDTP(_TreePolicy):
    """Return-conditioned decision tree policy, ``a = pi(s, RTG, t)``.

    Parameters
    ----------
    n_estimators : int, number of trees K.
    max_depth : int, depth D of each tree.
    seed : int, XGBoost's random state.
    verbose : bool, show a progress bar while fitting.
    **xgb_params : passed to ``xgboost.XGBRegressor`` / ``XGBClassifier``.

    Attributes
    ----------
    model_, feature_names_, feature_importances_, fit_time_, env_id_ : as for RWDTP;
        the features are the observation entries, ``return-to-go`` and ``timestep``.
    max_return_ : float, highest episode return in the data: the default target.

    Run-time state (set by ``reset``, advanced by ``observe``)
    ---------------------------------------------------------
    target_return : ndarray of shape (n_envs,), return still wanted.
    timestep : ndarray of shape (n_envs,), steps taken in this episode.
    """

    _param_names = ("n_estimators", "max_depth", "seed", "verbose")
    _extra_feature_names = ("return-to-go", "timestep")

    def __init__(self, *, n_estimators=1000, max_depth=6, seed=0, verbose=True, **xgb_params):
        self.n_estimators = n_estimators
        self.max_depth = max_depth
        self.seed = seed
        self.verbose = verbose
        self.xgb_params = xgb_params

    def fit(self, dataset):
        """Fit to an :class:`~dtp_course.data.OfflineDataset`; returns ``self``."""
        rtg = returns_to_go(dataset.rewards, dataset.episode_starts)
        features = rcdtp_features(dataset.observations, rtg, dataset.timesteps)
        self._fit_trees(dataset, features, weights=None)
        self.max_return_ = float(dataset.episode_returns().max())
        return self

    def _extra_fitted(self):
        return {"max_return": self.max_return_}

    def predict(self, observations, returns_to_go, timesteps):
        """Actions for a batch of (state, return-to-go, timestep).

        Parameters
        ----------
        observations : ndarray of shape (n, obs_dim)
        returns_to_go : ndarray of shape (n,)
        timesteps : ndarray of shape (n,)
        """
        self._check_fitted()
        batch, _ = self._check_observations(observations)
        rtg = np.broadcast_to(np.asarray(returns_to_go, dtype=np.float32), (len(batch),))
        steps = np.broadcast_to(np.asarray(timesteps, dtype=np.float32), (len(batch),))
        return predict_actions(self.model_, rcdtp_features(batch, rtg, steps), self.action_space_)

    def reset(self, target_return=None):
        """Start episode(s): ``target_0 = target_return``, ``t = 0``. Returns ``self``.

        Parameters
        ----------
        target_return : float, or ndarray of shape (n_envs,) for side-by-side
            episodes. Default: ``max_return_``, the best return in the data.
            On expert data that best return can be a lucky outlier the policy
            cannot repeat; the grids in ``reproduce`` pass ``capped_target``
            (capped at the dataset's expert reference) instead.
        """
        self._check_fitted()
        target = self.max_return_ if target_return is None else target_return
        self.target_return = np.array(target, dtype=np.float64, ndmin=1)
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
        actions = predict_actions(self.model_, features, self.action_space_, flat=self.flat_trees_)
        return actions[0] if single else actions

    def observe(self, reward):
        """``target_{t+1} = target_t - r_t`` and ``t += 1``; ``reward`` float or shape (n_envs,)."""
        self.target_return = self.target_return - np.asarray(reward, dtype=np.float64)
        self.timestep = self.timestep + 1
