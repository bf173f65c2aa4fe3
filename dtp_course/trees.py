"""XGBoost plumbing shared by the tree policies: fit with a progress bar,
predict without the scikit-learn wrapper's overhead, and (de)serialise.

Kept apart from :mod:`dtp_course.policies` so that module shows only the
algorithm.
"""

import base64
import time

import numpy as np
import xgboost as xgb
from gymnasium import spaces
from tqdm.auto import tqdm

from .errors import CorruptFileError
from .fast_trees import clip_rows


class ProgressBar(xgb.callback.TrainingCallback):
    """A tqdm bar that advances by one per boosting round (one weak policy)."""

    def __init__(self, total, desc):
        self.total, self.desc = total, desc

    def before_training(self, model):
        self.bar = tqdm(total=self.total, desc=self.desc, unit="tree", leave=False)
        return model

    def after_iteration(self, model, epoch, evals_log):
        self.bar.update(1)
        return False  # False means: keep training

    def after_training(self, model):
        self.bar.close()
        return model


def fit_xgboost(features, actions, weights, discrete, n_estimators, max_depth, seed,
                verbose=True, desc="fitting trees", **xgb_params):
    """Fit ``XGBClassifier`` (discrete actions) or ``XGBRegressor`` (continuous).

    Parameters
    ----------
    features : ndarray of shape (n_samples, n_features)
    actions : ndarray of shape (n_samples,) int labels, or (n_samples, act_dim) floats
    weights : ndarray of shape (n_samples,) or None
    Returns
    -------
    (model, fit_seconds)
    """
    Model = xgb.XGBClassifier if discrete else xgb.XGBRegressor
    params = dict(tree_method="hist", n_estimators=n_estimators, max_depth=max_depth, random_state=seed)
    params.update(xgb_params)
    if verbose:
        params["callbacks"] = [ProgressBar(n_estimators, desc)]
    model = Model(**params)
    start = time.perf_counter()
    model.fit(features, actions, sample_weight=weights)
    return model, time.perf_counter() - start


def predict_actions(model, features, action_space, flat=None):
    """Actions for a batch of feature rows.

    With ``flat`` (a :class:`~dtp_course.fast_trees.FlatTrees` of ``model``)
    the trees are walked by compiled code, the fast path for a few rows at a
    time; without it the booster's in-place predict runs (best for big batches).

    Returns
    -------
    ndarray of shape (n,) int64 for ``Discrete``, else (n, act_dim) float32
    clipped to the space's bounds.
    """
    if flat is not None:
        raw = flat.predict(features)
    else:
        raw = model.get_booster().inplace_predict(features)
    if isinstance(action_space, spaces.Discrete):
        if flat is not None:
            labels = raw
        else:
            labels = (raw > 0.5).astype(np.int64) if raw.ndim == 1 else raw.argmax(axis=1)
        return labels + int(action_space.start)
    raw = np.asarray(raw, dtype=np.float32).reshape(len(features), -1)
    return clip_rows(raw, np.asarray(action_space.low, np.float32), np.asarray(action_space.high, np.float32))


def space_to_json(space):
    if isinstance(space, spaces.Discrete):
        return {"type": "Discrete", "n": int(space.n), "start": int(space.start)}
    if isinstance(space, spaces.Box):
        return {"type": "Box", "low": space.low.tolist(), "high": space.high.tolist(),
                "dtype": str(space.dtype)}
    raise TypeError(f"cannot store a {type(space).__name__} action space")


def space_from_json(data):
    if data["type"] == "Discrete":
        return spaces.Discrete(data["n"], start=data["start"])
    dtype = np.dtype(data["dtype"])
    return spaces.Box(np.array(data["low"], dtype=dtype), np.array(data["high"], dtype=dtype), dtype=dtype)


def model_to_text(model):
    """The booster as base64 UBJSON: exact, and safe inside a JSON file."""
    return base64.b64encode(bytes(model.get_booster().save_raw("ubj"))).decode("ascii")


def model_from_text(text, discrete, path):
    model = xgb.XGBClassifier() if discrete else xgb.XGBRegressor()
    try:
        model.load_model(bytearray(base64.b64decode(text)))
    except Exception as error:
        raise CorruptFileError(
            f"{path}: the tree model inside cannot be read ({error}); re-train and save the policy again"
        ) from error
    return model
