"""A fast path for single-step inference: every tree of a model as flat numpy arrays.

XGBoost's ``predict`` costs milliseconds per call whatever the model (setting
up a prediction for one row dominates). In a control loop we ask for one
action at a time, so this module walks the trees itself:

1. ``FlatTrees.from_xgboost`` reads the model's JSON dump once and lays all
   nodes of all trees end to end: ``feature``, ``threshold``, ``left`` (the
   right child is always ``left + 1`` in XGBoost's layout) and each leaf's value.
   A leaf points to itself with threshold ``+inf``, so walking past it stays put.
2. ``margin(x)`` starts one cursor per tree at its root and advances all of them
   one level per step, ``node = left[node] + (x[feature[node]] >= threshold[node])``,
   ``max_depth`` times, then sums the leaves each cursor reached (plus the base score).

The actions are XGBoost's (``tests/test_fast_trees.py`` checks them on every
model kind the policies fit); the cost is ``max_depth`` numpy steps over
``n_trees`` cursors, not a call into XGBoost.
"""

import json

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
    depth : int, enough steps to reach a leaf from every root
    objective : str, XGBoost's objective name
    """

    def __init__(self, feature, threshold, left, value, roots, base_margin, depth, objective):
        self.feature, self.threshold, self.left, self.value = feature, threshold, left, value
        self.roots, self.base_margin, self.depth, self.objective = roots, base_margin, depth, objective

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
        offset, depth = 0, 0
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
            node_ids = np.arange(n)
            features.append(np.where(leaf, 0, np.array(tree["split_indices"], dtype=np.int64)))
            thresholds.append(threshold)
            lefts.append(np.where(leaf, node_ids, left) + offset)
            values.append(value)
            roots.append(offset)
            depth = max(depth, _depth(left))
            offset += n
        return cls(np.concatenate(features), np.concatenate(thresholds), np.concatenate(lefts),
                   np.concatenate(values), np.array(roots, dtype=np.int64), base_margin, depth, objective)

    def margin(self, x):
        """Raw scores, shape (n, n_outputs), for ``x`` of shape (n, n_features) float32."""
        x = np.asarray(x, dtype=np.float32)
        if len(x) == 1:  # the control-loop case: 1-D takes are the cheapest numpy steps
            row, node, take = x[0], self.roots, np.take
            for _ in range(self.depth):
                node = take(self.left, node) + (take(row, take(self.feature, node)) >= take(self.threshold, node))
            return (take(self.value, node, axis=0).sum(axis=0) + self.base_margin)[None]
        rows = np.arange(len(x))[:, None]
        node = np.broadcast_to(self.roots, (len(x), len(self.roots)))
        for _ in range(self.depth):
            node = self.left[node] + (x[rows, self.feature[node]] >= self.threshold[node])
        return self.value[node].sum(axis=1) + self.base_margin

    def predict(self, x):
        """What the XGBoost sklearn model's ``predict`` returns: values, or class labels."""
        margin = self.margin(x)
        if self.objective == "binary:logistic":
            return (margin[:, 0] > 0).astype(np.int64)
        if self.objective.startswith("multi:"):
            return margin.argmax(axis=1)
        return margin


def _depth(left):
    """Depth of a tree given its left-children array (children come after parents)."""
    depth = np.zeros(len(left), dtype=np.int64)
    for node in range(len(left)):
        if left[node] != -1:
            depth[left[node]] = depth[left[node] + 1] = depth[node] + 1
    return int(depth.max())
