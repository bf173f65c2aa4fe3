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

from .errors import CorruptFileError, InvalidInputError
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
        For discrete actions the classifier is fitted on the labels' indices in
        ``classes`` (``np.unique(actions)``), as scikit-learn's classifiers do,
        so any label set works (a space with ``start=1``, a class missing from the data).

    Returns
    -------
    (model, fit_seconds, classes): ``classes`` is the ndarray of labels (discrete), else None.
    """
    Model = xgb.XGBClassifier if discrete else xgb.XGBRegressor
    params = dict(tree_method="hist", n_estimators=n_estimators, max_depth=max_depth, random_state=seed)
    params.update(xgb_params)
    if verbose:
        params["callbacks"] = [ProgressBar(n_estimators, desc)]
    classes = None
    if discrete:
        classes, actions = np.unique(actions, return_inverse=True)
        if len(classes) < 2:
            raise InvalidInputError(f"every action in the data is {classes[0]}: a classifier needs two labels "
                                    "or more (the policy would be that one action)")
    model = Model(**params)
    start = time.perf_counter()
    try:
        model.fit(features, actions, sample_weight=weights)
    except (xgb.core.XGBoostError, ValueError, TypeError) as error:  # a parameter XGBoost refuses
        raise InvalidInputError(f"XGBoost refused the fit: {first_line(error)}. Check the XGBoost "
                                f"parameters ({', '.join(sorted(xgb_params)) or 'none given'})") from None
    return model, time.perf_counter() - start, classes


def first_line(error):
    """The first line of an error's message (XGBoost appends a stack trace to its own)."""
    import re

    lines = [line.strip() for line in str(error).splitlines() if line.strip()]
    # XGBoost's own start "[12:34:56] /path/to/source.cc:29: "; the path means nothing to a user.
    return re.sub(r"^\[[\d:]+\] \S+:\d+: ", "", lines[0]) if lines else type(error).__name__


def predict_actions(model, features, action_space, flat=None, classes=None):
    """Actions for a batch of feature rows.

    With ``flat`` (a :class:`~dtp_course.fast_trees.FlatTrees` of ``model``)
    the trees are walked by compiled code, the fast path for a few rows at a
    time; without it the booster's in-place predict runs (best for big batches).

    Returns
    -------
    ndarray of shape (n,) int64 for ``Discrete`` (``classes[index]``), else
    (n, act_dim) float32 clipped to the space's bounds.
    """
    if len(features) == 0:  # XGBoost cannot predict no rows; the answer is no actions
        if isinstance(action_space, spaces.Discrete):
            return np.empty(0, dtype=np.int64)
        return np.empty((0, int(np.prod(action_space.shape))), dtype=np.float32)
    if flat is not None:
        raw = flat.predict(features)
    else:
        raw = model.get_booster().inplace_predict(features)
    if isinstance(action_space, spaces.Discrete):
        if flat is not None:
            labels = raw
        else:
            labels = (raw > 0.5).astype(np.int64) if raw.ndim == 1 else raw.argmax(axis=1)
        return np.asarray(classes, dtype=np.int64)[labels]
    raw = np.asarray(raw, dtype=np.float32).reshape(len(features), -1)
    low = np.asarray(action_space.low, np.float32).reshape(-1)
    high = np.asarray(action_space.high, np.float32).reshape(-1)
    if raw.shape[1] != low.size:  # clip_rows would read past the bounds
        raise InvalidInputError(f"the trees give {raw.shape[1]} action values but the action space has {low.size}")
    return clip_rows(raw, low, high)


def space_to_json(space):
    if isinstance(space, spaces.Discrete):
        return {"type": "Discrete", "n": int(space.n), "start": int(space.start)}
    if isinstance(space, spaces.Box):
        return {"type": "Box", "low": space.low.tolist(), "high": space.high.tolist(),
                "dtype": str(space.dtype)}
    raise TypeError(f"cannot store a {type(space).__name__} action space")


def space_from_json(data):
    """The action space stored by :func:`space_to_json`; raises ValueError/KeyError/TypeError on a bad one."""
    if data["type"] == "Discrete":
        n, start = data["n"], data["start"]
        if not (isinstance(n, int) and isinstance(start, int) and n >= 1):
            raise ValueError(f"a Discrete space needs integer n >= 1 and start (got n={n!r}, start={start!r})")
        return spaces.Discrete(n, start=start)
    if data["type"] != "Box":
        raise ValueError(f"unknown action space type {data['type']!r}")
    dtype = np.dtype(data["dtype"])
    low, high = np.array(data["low"], dtype=dtype), np.array(data["high"], dtype=dtype)
    if low.shape != high.shape or low.ndim != 1 or low.size == 0 or not np.all(low <= high):
        raise ValueError(f"a Box needs 1-D low <= high of one shape (got {low.shape} and {high.shape})")
    return spaces.Box(low, high, dtype=dtype)


def model_to_text(model):
    """The booster as base64 UBJSON: exact, and safe inside a JSON file."""
    return base64.b64encode(model_bytes(model)).decode("ascii")


def model_bytes(model):
    return bytes(model.get_booster().save_raw("ubj"))


def model_from_text(text, discrete, path, sha256=None):
    """The XGBoost model stored by :func:`model_to_text`.

    XGBoost aborts or crashes the whole process (SIGABRT, SIGSEGV: a Jupyter
    kernel dies) on some damaged models, so the bytes are checked first:
    against ``sha256`` when the file has one. A file without one (version 1)
    has its model read once in a child process (:func:`_loads_in_child`), and
    only if that child survives is it read here.
    """
    import hashlib

    try:
        raw = base64.b64decode(text, validate=True) if isinstance(text, str) else b""
    except ValueError:
        raw = b""
    if sha256 is not None:
        intact = hashlib.sha256(raw).hexdigest() == sha256
    else:
        intact = len(raw) > 2 and raw[:1] == b"{" and raw[-1:] == b"}" and _loads_in_child(raw)
    if not intact:
        raise CorruptFileError(f"{path}: the tree model inside is damaged or missing; re-train and save the "
                               "policy again")
    model = xgb.XGBClassifier() if discrete else xgb.XGBRegressor()
    try:
        model.load_model(bytearray(raw))
    except Exception as error:
        raise CorruptFileError(
            f"{path}: the tree model inside cannot be read ({first_line(error)}); re-train and save the policy again"
        ) from None
    return model


_CHILD_CHECK = """
import sys
import numpy as np
import xgboost as xgb
booster = xgb.Booster()
booster.load_model(bytearray(sys.stdin.buffer.read()))
booster.save_raw("json")
booster.inplace_predict(np.zeros((2, booster.num_features()), dtype=np.float32))
"""


def _loads_in_child(raw, timeout=300):
    """True if a child process can load and run the model ``raw`` without dying or raising."""
    import subprocess
    import sys

    try:
        result = subprocess.run([sys.executable, "-c", _CHILD_CHECK], input=raw, capture_output=True,
                                timeout=timeout)
    except (OSError, subprocess.SubprocessError):
        return False
    return result.returncode == 0
