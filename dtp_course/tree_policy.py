"""What RWDTP and RCDTP share, kept out of :mod:`dtp_course.policies` so that module shows the algorithm.

:class:`TreePolicy` is a scikit-learn estimator: it carries XGBoost's keyword
parameters beside its own (``get_params`` / ``set_params``), checks every
hyperparameter by type and range, fits the trees, walks them per step, and
saves and loads one portable JSON file (:func:`load_policy`), all from one
list of fitted attributes.
"""

import hashlib
import json
import math
from pathlib import Path

import numpy as np
from sklearn.base import BaseEstimator

from .atomic import atomic_target
from .dataset import OfflineDataset
from .errors import CorruptFileError, EnvironmentMismatchError, InvalidInputError, NotFittedError
from .fast_trees import FlatTrees, all_finite
from .trees import (
    fit_xgboost,
    model_bytes,
    model_from_text,
    model_to_text,
    predict_actions,
    space_from_json,
    space_to_json,
)

__all__ = ["TreePolicy", "load_policy", "FILE_FORMAT", "FILE_VERSION"]

FILE_FORMAT = "dtp-course/policy"
FILE_VERSION = 2      # 2 added the model's SHA-256 and the class labels; version 1 files still load
READS_VERSIONS = (1, 2)
MAX_SEED = 2 ** 63 - 1  # XGBoost's random_state is a C long
FLOAT32_MAX = float(np.finfo(np.float32).max)
POLICY_CLASSES = {}   # class name -> class, filled as the policies are defined


def _xgb_parameter_names():
    """Keyword parameters of XGBoost's scikit-learn estimators that a tree policy passes through."""
    import xgboost as xgb

    names = set(xgb.XGBRegressor().get_params()) | {"min_split_loss"}
    return names - {"n_estimators", "max_depth", "random_state", "callbacks", "kwargs", "gamma", "verbosity"}


# Fitted state shared by both policies, as (attribute, to JSON, from JSON): save and load read this one list.
_FITTED = (
    ("action_space_", space_to_json, space_from_json),
    ("observation_dim_", int, int),
    ("feature_names_", list, tuple),
    ("feature_importances_", lambda a: np.asarray(a).tolist(), lambda v: np.asarray(v, dtype=np.float32)),
    ("fit_time_", float, float),
    ("env_id_", lambda v: v, lambda v: v),
    ("dataset_id_", lambda v: v, lambda v: v),
    ("ref_min_score_", lambda v: v, lambda v: v),
    ("ref_max_score_", lambda v: v, lambda v: v),
)


class TreePolicy(BaseEstimator):
    """What both policies share: scikit-learn parameters, checks, ``act``, save and load.

    XGBoost's own keyword parameters (``max_bin=64``, ``subsample=0.8``, ...)
    are carried in ``xgb_params`` the way ``xgboost.XGBModel`` carries its
    ``kwargs``: ``get_params`` lists them beside the policy's own, so
    ``sklearn.base.clone``, ``set_params`` and ``ParameterGrid`` sweeps see them.
    """

    _extra_feature_names = ()
    _extra_fitted = ()

    def __init_subclass__(cls, **kwargs):
        super().__init_subclass__(**kwargs)
        POLICY_CLASSES[cls.__name__] = cls   # so load_policy finds RWDTP and RCDTP by the name in the file

    # -- scikit-learn parameters

    def get_params(self, deep=True):
        params = super().get_params(deep=deep)
        params.update(getattr(self, "xgb_params", {}))
        return params

    def set_params(self, **params):
        own = set(self._get_param_names())
        extra = {k: v for k, v in params.items() if k not in own}
        self._check_xgb_names(extra)
        for name, value in params.items():
            if name in own:
                setattr(self, name, value)
        self.xgb_params = {**self.xgb_params, **extra}
        return self

    def _check_xgb_names(self, names):
        name = type(self).__name__
        for key in names:
            if key == "gamma":  # only RCDTP gets here: RWDTP's gamma is its own parameter
                raise InvalidInputError(f"{name} has no gamma: its return-to-go is undiscounted. For XGBoost's "
                                        "minimum split loss (also called gamma) pass min_split_loss=")
            if key == "p":
                raise InvalidInputError(f"{name} has no p: it weighs every sample 1 and conditions on the "
                                        "return-to-go instead; p is RWDTP's return power")
            if key in ("seed", "random_state"):
                continue
            if key not in _xgb_parameter_names():
                raise InvalidInputError(f"{name} has no parameter {key!r}. Its own are "
                                        f"{', '.join(self._get_param_names())}; any other must be an "
                                        "XGBoost parameter (e.g. max_bin, subsample, learning_rate)")

    def _check_params(self):
        """Type and range of every hyperparameter (called by ``fit``); raises InvalidInputError."""
        _check_int(self.n_estimators, "n_estimators", low=1)
        _check_int(self.max_depth, "max_depth", low=1)
        _check_int(self.seed, "seed", low=0, high=MAX_SEED)
        if not isinstance(self.verbose, (bool, np.bool_)):
            raise InvalidInputError(f"verbose must be True or False (got {self.verbose!r})")
        self._check_xgb_names(self.xgb_params)

    # -- fitting

    @staticmethod
    def _check_dataset(dataset):
        if not isinstance(dataset, OfflineDataset):
            raise InvalidInputError(f"fit takes an OfflineDataset (from load_dataset or OfflineDataset.from_arrays), "
                                    f"not {type(dataset).__name__}")

    def _fit_trees(self, dataset, features, weights):
        if not isinstance(dataset, OfflineDataset):
            raise InvalidInputError(f"fit takes an OfflineDataset (from load_dataset or OfflineDataset.from_arrays), "
                                    f"not {type(dataset).__name__}")
        self.model_, self.fit_time_, self.classes_ = fit_xgboost(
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

    def __sklearn_is_fitted__(self):
        return hasattr(self, "model_")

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
        observations = _float_array(observations, "observations")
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

    def _actions(self, features, flat=None):
        return predict_actions(self.model_, features, self.action_space_, flat=flat,
                               classes=getattr(self, "classes_", None))

    # -- the policy protocol (dtp_course.protocols.Policy)

    def reset(self, target_return=None):
        """Start an episode (nothing to do for a memoryless policy). Returns ``self``."""
        return self

    def observe(self, reward):
        """Take the reward of the last step (nothing to do for a memoryless policy)."""

    # -- files

    def save(self, path):
        """Write the fitted policy to one portable JSON file at ``path``, atomically.

        The file is written beside ``path`` and moved over it only once complete,
        so a failed write (a full disk) leaves an older file at ``path`` intact.
        """
        self._check_fitted()
        fitted = {name.rstrip("_"): to_json(getattr(self, name))
                  for name, to_json, _ in _FITTED + self._extra_fitted}
        if getattr(self, "classes_", None) is not None:
            fitted["classes"] = [int(c) for c in self.classes_]
        params = {k: getattr(self, k) for k in self._get_param_names()}
        document = {
            "format": FILE_FORMAT,
            "format_version": FILE_VERSION,
            "class": type(self).__name__,
            "params": params | {"xgb_params": self.xgb_params},
            "fitted": fitted,
            "model": model_to_text(self.model_),
            "model_sha256": hashlib.sha256(model_bytes(self.model_)).hexdigest(),
        }
        path = Path(path)
        if not path.parent.is_dir():
            raise InvalidInputError(f"cannot save to {path}: folder {path.parent} does not exist")
        with atomic_target(path) as tmp:
            tmp.write_text(json.dumps(document))
        return path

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


def _check_int(value, name, low, high=None):
    if isinstance(value, (bool, np.bool_)) or not isinstance(value, (int, np.integer)) or value < low \
            or (high is not None and value > high):
        what = "a positive integer" if low == 1 else f"an integer >= {low}"
        if high is not None:
            what = f"an integer in [{low}, {high}]"
        raise InvalidInputError(f"{name} must be {what} (got {value!r})")


def _check_real(value, name):
    if isinstance(value, (bool, np.bool_)) or not isinstance(value, (int, float, np.integer, np.floating)) \
            or not _finite(value):
        raise InvalidInputError(f"{name} must be a finite number (got {value!r})")


def _finite(value):
    try:
        return math.isfinite(value)
    except OverflowError:  # an int beyond the float range
        return False


def _float_array(values, name, dtype=np.float32):
    try:
        array = np.asarray(values)
        if array.dtype.kind not in "biuf":
            raise TypeError(f"dtype {array.dtype}")
        with np.errstate(over="ignore", invalid="ignore"):  # too large for float32 becomes inf, refused by callers
            return array.astype(dtype, copy=False)
    except (TypeError, ValueError, OverflowError) as error:
        raise InvalidInputError(f"{name} must be numbers ({error})") from None


def _check_loaded_state(policy):
    """Types and ranges of the fitted state read from a file; raises ValueError (the file is damaged)."""
    if policy.observation_dim_ < 1 or not all(isinstance(name, str) for name in policy.feature_names_):
        raise ValueError("observation_dim must be >= 1 and feature names strings")
    for name in ("env_id_", "dataset_id_"):
        if getattr(policy, name) is not None and not isinstance(getattr(policy, name), str):
            raise ValueError(f"{name.rstrip('_')} must be a string or null (got {getattr(policy, name)!r})")
    for name in ("ref_min_score_", "ref_max_score_", "max_return_"):
        value = getattr(policy, name, None)
        if (value is not None or name == "max_return_" and hasattr(policy, name)) and (
                isinstance(value, bool) or not isinstance(value, (int, float)) or not _finite(value)):
            raise ValueError(f"{name.rstrip('_')} must be a finite number (got {value!r})")
    if len(policy.feature_importances_) != len(policy.feature_names_):
        raise ValueError(f"{len(policy.feature_importances_)} feature importances for "
                         f"{len(policy.feature_names_)} features")


def _check_model_outputs(policy, discrete, path):
    """The trees must give what the action space takes: class scores for Discrete, act_dim values for a Box."""
    learner = json.loads(policy.model_.get_booster().save_config())["learner"]
    objective, params = learner["objective"]["name"], learner["learner_model_param"]
    classifier = objective.startswith(("binary:", "multi:"))
    if discrete:
        space = policy.action_space_
        n_classes = max(int(params["num_class"]), 2)
        fits = classifier and n_classes == len(policy.classes_) and bool(np.all(
            (policy.classes_ >= space.start) & (policy.classes_ < space.start + space.n)))
        wanted = f"{len(policy.classes_)} classes inside {space}"
    else:
        size = int(np.prod(policy.action_space_.shape))
        fits = not classifier and max(int(params["num_target"]), 1) == size
        wanted = f"{size} action values"
    if not fits:
        raise CorruptFileError(f"{path}: its trees ({objective}) do not give {wanted}, as its action space "
                               "says; the file is damaged: re-train and save it again")


def load_policy(path, env_id=None):
    """Read an RWDTP or RCDTP written by ``save``; see :meth:`RWDTP.load`."""
    path = Path(path)
    if not path.is_file():
        raise CorruptFileError(f"no policy file at {path}" + (" (it is a folder)" if path.is_dir() else ""))
    try:
        document = json.loads(path.read_text())
        if not isinstance(document, dict) or document.get("format") != FILE_FORMAT:
            raise ValueError(f"not a {FILE_FORMAT} file")
    except Exception as error:
        raise CorruptFileError(
            f"{path} is not a readable dtp-course policy file ({type(error).__name__}: {error}); "
            "it may be truncated or from another program. Re-train and save it again."
        ) from None
    version = document.get("format_version")
    if version not in READS_VERSIONS:
        raise CorruptFileError(f"{path} has policy file version {version!r}; this dtp-course reads versions "
                               f"{', '.join(map(str, READS_VERSIONS))}. Upgrade dtp-course, or re-train and save.")
    try:
        cls = POLICY_CLASSES[document["class"]]
        params, fitted = dict(document["params"]), document["fitted"]
        xgb_params = params.pop("xgb_params")
        policy = cls(**params, **xgb_params)
        for name, _, from_json in _FITTED + cls._extra_fitted:
            setattr(policy, name, from_json(fitted[name.rstrip("_")]))
        discrete = fitted["action_space"]["type"] == "Discrete"
        policy.classes_ = (np.asarray(fitted.get("classes", np.arange(policy.action_space_.n)), dtype=np.int64)
                           if discrete else None)
        if policy.observation_dim_ + len(cls._extra_feature_names) != len(policy.feature_names_):
            raise ValueError(f"observation_dim {policy.observation_dim_} does not match "
                             f"{len(policy.feature_names_)} feature names")
        _check_loaded_state(policy)
        policy._check_params()
    except (KeyError, TypeError, ValueError, AssertionError, OverflowError, InvalidInputError) as error:
        raise CorruptFileError(f"{path} holds a damaged policy ({type(error).__name__}: {error}); "
                               "re-train and save it again") from None
    policy.model_ = model_from_text(document.get("model"), discrete, path, sha256=document.get("model_sha256"))
    n_features = policy.model_.get_booster().num_features()
    if n_features != len(policy.feature_names_):
        raise CorruptFileError(f"{path}: the trees read {n_features} features but the file names "
                               f"{len(policy.feature_names_)}; re-train and save it again")
    _check_model_outputs(policy, discrete, path)
    if env_id is not None:
        policy.check_env(env_id)
    return policy


def _finite_column(values, n, name):
    column = _float_array(values, name)
    if column.ndim > 1 or (column.ndim == 1 and len(column) not in (1, n)):
        raise InvalidInputError(f"{name} must be a number or an array of shape ({n},) (got shape {column.shape})")
    if not np.isfinite(column).all():
        raise InvalidInputError(f"{name} must be finite (got NaN or inf)")
    return np.broadcast_to(column, (n,))
