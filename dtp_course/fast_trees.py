"""A fast path for single-step inference: every tree of a model as flat arrays.

XGBoost's ``predict`` costs about a millisecond or more per call whatever the
model (setting up a prediction dominates). In a control loop we ask for one
action at a time, so this module walks the trees itself:

1. ``FlatTrees.from_xgboost`` reads the model's JSON dump once and lays all
   nodes of all trees end to end in one table, a row of 16 bytes per node:
   the feature it splits on, the row of its left child (the right child is
   always ``left + 1`` in XGBoost's layout) and the threshold. Each leaf's
   value (a vector for multi-output trees) sits in a separate table.
2. A leaf points to *itself* with threshold ``+inf``, so every walk can take
   exactly ``depth`` steps, ``node = left[node] + (x[feature[node]] >= threshold[node])``,
   without asking whether it has arrived.
3. ``margin(x)`` walks 16 trees side by side, one level at a time. Each step
   of one walk waits for a memory read; 16 independent walks let the CPU
   wait for 16 reads at once. For a batch (side-by-side episodes) each block
   of 16 trees serves every row before the next block is read. On hopper's RWDTP (300 trees of depth 11,
   350k nodes, more than the CPU's fast caches hold) that is about 3.5x
   faster than walking the trees one after another (``benchmarks/inference.py``).

The actions are XGBoost's (``tests/test_fast_trees.py`` checks every model kind
the policies fit).
"""

import json

import numba
import numpy as np

LANES = 16  # trees walked side by side


class FlatTrees:
    """All trees of an XGBoost model, flattened.

    Attributes
    ----------
    nodes : ndarray of int32, shape (n_nodes, 4)
        Per node: split feature, row of the left child (a leaf: its own row),
        threshold as float32 bits (a leaf: ``+inf``), padding. Go right when
        ``x[feature] >= threshold``.
    value : ndarray of float32, shape (n_nodes, n_outputs); nonzero at leaves only
    roots : ndarray of int64, shape (n_trees,)
    depth : int, steps from a root to the deepest leaf
    base_margin : ndarray of float32, shape (n_outputs,)
    objective : str, XGBoost's objective name
    """

    def __init__(self, nodes, value, roots, depth, base_margin, objective):
        self.nodes, self.value, self.roots, self.depth = nodes, value, roots, depth
        self.base_margin, self.objective = base_margin, objective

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

        tables, values, roots = [], [], []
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
            table = np.zeros((n, 4), dtype=np.int32)
            table[:, 0] = np.where(leaf, 0, np.array(tree["split_indices"], dtype=np.int64))
            table[:, 1] = np.where(leaf, np.arange(n), left) + offset
            table.view(np.float32)[:, 2] = np.where(leaf, np.inf, np.array(tree["split_conditions"], np.float32))
            tables.append(table)
            values.append(value)
            roots.append(offset)
            offset += n
        nodes = np.concatenate(tables)
        roots = np.array(roots, dtype=np.int64)
        return cls(nodes, np.concatenate(values), roots, _depth(nodes, roots), base_margin, objective)

    def margin(self, x):
        """Raw scores, shape (n, n_outputs), for ``x`` of shape (n, n_features)."""
        x = np.ascontiguousarray(x, dtype=np.float32)
        return _walk(x, self.roots, self.nodes, self.value, self.base_margin, self.depth)

    def predict(self, x):
        """What the XGBoost sklearn model's ``predict`` returns: values, or class labels."""
        margin = self.margin(x)
        if self.objective == "binary:logistic":
            return (margin[:, 0] > 0).astype(np.int64)
        if self.objective.startswith("multi:"):
            return margin.argmax(axis=1)
        return margin


def _depth(nodes, roots):
    """Levels below the roots, found one level at a time for all trees at once."""
    level, depth = roots, 0
    while True:
        inner = level[nodes[level, 1] != level]  # leaves point to themselves
        if len(inner) == 0:
            return depth
        children = nodes[inner, 1].astype(np.int64)
        level, depth = np.concatenate([children, children + 1]), depth + 1


@numba.njit(cache=True, nogil=True)
def _walk(x, roots, nodes, value, base_margin, depth):
    threshold = nodes.view(np.float32)
    out = np.empty((x.shape[0], value.shape[1]), dtype=np.float32)
    out[:] = base_margin
    lanes = np.empty(LANES, dtype=np.int64)
    for first in range(0, roots.shape[0], LANES):  # a block of trees, reused for every row while it is in cache
        width = min(LANES, roots.shape[0] - first)
        for row in range(x.shape[0]):
            for lane in range(width):
                lanes[lane] = roots[first + lane]
            for _ in range(depth):  # independent walks: their memory reads overlap
                for lane in range(width):
                    node = lanes[lane]
                    lanes[lane] = nodes[node, 1] + (x[row, nodes[node, 0]] >= threshold[node, 2])
            for lane in range(width):
                for k in range(value.shape[1]):
                    out[row, k] += value[lanes[lane], k]
    return out


# Small checks of the per-step path, compiled too: numpy's clip and isfinite().all() cost
# several microseconds each on a single row, as much as walking 100 trees.

@numba.njit(cache=True, nogil=True)
def all_finite(x):
    """True when no entry of ``x`` is NaN or infinite."""
    for value in x.flat:
        if not np.isfinite(value):
            return False
    return True


@numba.njit(cache=True, nogil=True)
def clip_rows(values, low, high):
    """``values`` (n, d) clipped to ``[low, high]`` (each of shape (d,)), as a new float32 array."""
    out = np.empty(values.shape, dtype=np.float32)
    for i in range(values.shape[0]):
        for j in range(values.shape[1]):
            out[i, j] = min(max(values[i, j], low[j]), high[j])
    return out
