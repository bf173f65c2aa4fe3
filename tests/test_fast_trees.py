"""The compiled tree walk gives XGBoost's own predictions, on every model kind the policies fit."""

import numpy as np
import pytest
import xgboost as xgb

from dtp_course.fast_trees import FlatTrees

RNG = np.random.default_rng(0)
X = RNG.normal(size=(3000, 6)).astype(np.float32)


@pytest.mark.parametrize("strategy", ["one_output_per_tree", "multi_output_tree"])
def test_regressor_predictions_match_xgboost(strategy):
    targets = np.column_stack([np.sin(X[:, 0]) + X[:, 1] * X[:, 2], np.cos(X[:, 3]), X[:, 4] > 0])
    model = xgb.XGBRegressor(n_estimators=30, max_depth=7, tree_method="hist", multi_strategy=strategy,
                             max_bin=64).fit(X, targets)
    flat = FlatTrees.from_xgboost(model.get_booster())
    np.testing.assert_allclose(flat.predict(X), model.predict(X), rtol=0, atol=1e-5)
    np.testing.assert_allclose(flat.predict(X[:1]), model.predict(X[:1]), rtol=0, atol=1e-5)


def test_single_output_regressor_and_weights():
    model = xgb.XGBRegressor(n_estimators=20, max_depth=5).fit(X, X[:, 0] ** 2, sample_weight=RNG.random(len(X)))
    np.testing.assert_allclose(FlatTrees.from_xgboost(model.get_booster()).predict(X)[:, 0], model.predict(X),
                               atol=1e-5)


@pytest.mark.parametrize("n_classes", [2, 3])
def test_classifier_labels_match_xgboost(n_classes):
    labels = (X[:, 0] > 0).astype(int) + (n_classes == 3) * (X[:, 1] > 0.3)
    model = xgb.XGBClassifier(n_estimators=20, max_depth=6).fit(X, labels)
    flat = FlatTrees.from_xgboost(model.get_booster())
    np.testing.assert_array_equal(flat.predict(X), model.predict(X))


def test_walk_depth_and_single_leaf_trees():
    deep = xgb.XGBRegressor(n_estimators=5, max_depth=4, tree_method="hist").fit(X, X[:, 0] * X[:, 1])
    assert FlatTrees.from_xgboost(deep.get_booster()).depth == 4
    # a constant target: every tree is a single leaf (depth 0), and walks still add its value
    stump = xgb.XGBRegressor(n_estimators=3, max_depth=3, base_score=0.0).fit(X, np.full(len(X), 2.5))
    flat = FlatTrees.from_xgboost(stump.get_booster())
    assert flat.depth == 0
    np.testing.assert_allclose(flat.predict(X[:10])[:, 0], stump.predict(X[:10]), atol=1e-5)


def test_more_trees_than_lanes_and_uneven_last_block():
    model = xgb.XGBRegressor(n_estimators=37, max_depth=3).fit(X, np.sin(X[:, 2]))  # 37 = 2 x 16 + 5
    np.testing.assert_allclose(FlatTrees.from_xgboost(model.get_booster()).predict(X)[:, 0], model.predict(X),
                               atol=1e-5)
