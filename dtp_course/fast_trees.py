"""A fast path for single-step inference: every tree of a model as flat arrays.

XGBoost's ``predict`` costs about a millisecond or more per call whatever the
model (setting up a prediction dominates). In a control loop we ask for one
action at a time, so this module walks the trees itself:

1. ``FlatTrees.from_xgboost`` reads the model's JSON dump once and lays all
   nodes of all trees end to end: ``feature``, ``threshold``, ``left`` (the
   right child is always ``left + 1`` in XGBoost's layout) and each leaf's value
   (a vector for multi-output trees). Leaves have threshold ``+inf``.
2. ``margin(x)`` walks every tree from its root, going right when
   ``x[feature] >= threshold``, and adds up the leaves it reaches plus the
   base score: a plain loop, compiled by numba.

The actions are XGBoost's (``tests/test_fast_trees.py`` checks every model kind
the policies fit).
"""

import json

import numba
import numpy as np


class FlatTrees:
    """All trees of an XGBoost model, flattened.

    Attributes
    ----------
    feature, left : ndarray of int64, shape (n_nodes,)
    threshold : ndarray of float32, shape (n_nodes,); go right when ``x >= threshold``
    value : ndarray of float32, shape (n_nodes, n_outputs); nonzero at leaves only
    roots : ndarray of int64, shape (n_trees,)
    base_margin : ndarray of float32, shape (n_outputs,)
    objective : str, XGBoost's objective name
    """

    def __init__(self, feature, threshold, left, value, roots, base_margin, objective):
        self.feature, self.threshold, self.left, self.value = feature, threshold, left, value
        self.roots, self.base_margin, self.objective = roots, base_margin, objective

    @classmethod
    def from_xgboost(cls, booster):
        """Flatten a fitted ``xgboost.Booster`` (regression, binary or multi-class)."""
        learner = json.loads(booster.save_raw("json"))["learner"]
        model = learner["gradient_booster"]["model"]
        objective = learner["objective"]["name"]
        n_outputs = max(int(learner["learner_model_param"]["num_class"]),
                        int(learner["learner_model_param"]["num_target"]), 1)
        base = np.array(json.loads(learner["learner_model_param"]["base_score"]), dtype=np.float64)
        if objective == "binary:logistic":
            base = np.log(base / (1 - base))  # stored as a probability; trees add log-odds
        base_margin = np.broadcast_to(base, (n_outputs,)).astype(np.float32)

        features, thresholds, lefts, values, roots = [], [], [], [], []
        offset = 0
        for tree, group in zip(model["trees"], model["tree_info"]):
            left = np.array(tree["left_children"], dtype=np.int64)
            right = np.array(tree["right_children"], dtype=np.int64)
            n = len(left)
            leaf = left == -1
            if not np.array_equal(right[~leaf], left[~leaf] + 1):
                raise ValueError("unexpected XGBoost tree layout: right child is not left + 1")
            value = np.zeros((n, n_outputs), dtype=np.float32)
            width = int(tree["tree_param"]["size_leaf_vector"])
            if width > 1:  # multi_output_tree: a vector per leaf, indexed by right_children at leaves
                leaf_weights = np.array(tree["leaf_weights"], dtype=np.float32).reshape(-1, width)
                value[leaf] = leaf_weights[right[leaf]]
            else:  # one output per tree: the leaf value sits in split_conditions
                value[leaf, group] = np.array(tree["split_conditions"], dtype=np.float32)[leaf]
            threshold = np.array(tree["split_conditions"], dtype=np.float32)
            threshold[leaf] = np.inf
            features.append(np.where(leaf, 0, np.array(tree["split_indices"], dtype=np.int64)))
            thresholds.append(threshold)
            lefts.append(np.where(leaf, -1, left + offset))
            values.append(value)
            roots.append(offset)
            offset += n
        return cls(np.concatenate(features), np.concatenate(thresholds), np.concatenate(lefts),
                   np.concatenate(values), np.array(roots, dtype=np.int64), base_margin, objective)

    def margin(self, x):
        """Raw scores, shape (n, n_outputs), for ``x`` of shape (n, n_features)."""
        x = np.ascontiguousarray(x, dtype=np.float32)
        return _walk(x, self.roots, self.feature, self.threshold, self.left, self.value, self.base_margin)

    def predict(self, x):
        """What the XGBoost sklearn model's ``predict`` returns: values, or class labels."""
        margin = self.margin(x)
        if self.objective == "binary:logistic":
            return (margin[:, 0] > 0).astype(np.int64)
        if self.objective.startswith("multi:"):
            return margin.argmax(axis=1)
        return margin


@numba.njit(cache=True, nogil=True)
def _walk(x, roots, feature, threshold, left, value, base_margin):
    out = np.empty((x.shape[0], value.shape[1]), dtype=np.float32)
    for row in range(x.shape[0]):
        total = base_margin.copy()
        for root in roots:
            node = root
            while threshold[node] != np.inf:  # internal node
                node = left[node] + (x[row, feature[node]] >= threshold[node])
            total += value[node]
        out[row] = total
    return out

