"""The explainability plots draw what they say: feature names, cut branches, diagonals, a static figure first."""

import matplotlib

matplotlib.use("Agg")

import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pandas as pd  # noqa: E402
import pytest  # noqa: E402

from dtp_course import RWDTP, plots  # noqa: E402
from dtp_course.experiments import paper  # noqa: E402


@pytest.fixture(scope="module")
def policy():
    from dtp_course import OfflineDataset
    from gymnasium import spaces

    rng = np.random.default_rng(0)
    obs = rng.uniform(-1, 1, (400, 2)).astype(np.float32)
    starts = np.zeros(400, bool)
    starts[::20] = True
    labels = ((obs[:, 0] > 0) ^ (obs[:, 1] > 0.3)).astype(np.int64)  # needs more than one split level
    data = OfflineDataset.from_arrays(obs, labels, np.ones(400), starts,
                                      spaces.Discrete(2), env_id="CartPole-v1", dataset_id="toy/line-v0",
                                      observation_names=("pole angle", "pole angular velocity"))
    return RWDTP(n_estimators=3, max_depth=3, verbose=False).fit(data)


def texts(ax):
    return [t.get_text() for t in ax.texts]


def test_tree_uses_feature_names_and_leaf_values(policy):
    ax = plots.tree(policy, 0)
    labels = texts(ax)
    assert any(label.startswith("pole angle\n<") for label in labels)
    assert not any(label.startswith("f0") for label in labels)
    assert any(label.startswith("leaf\n") for label in labels)
    plt.close("all")


def test_tree_cut_by_max_depth_and_bad_index(policy):
    full = [t for t in texts(plots.tree(policy, 0)) if t not in ("yes", "no")]
    cut = [t for t in texts(plots.tree(policy, 0, max_depth=1)) if t not in ("yes", "no")]
    assert len(cut) == 3 < len(full)  # the root and its two children only
    assert "..." in cut or all(t.startswith("leaf") for t in cut[1:])
    with pytest.raises(ValueError, match="out of range"):
        plots.tree(policy, 99)
    plt.close("all")


def test_action_map_and_distances_label_their_axes():
    x, y = np.linspace(-1, 1, 5), np.linspace(-2, 2, 4)
    ax = plots.action_map(x, y, np.ones((4, 5)), "angle (rad)", "rate (rad/s)", "torque (N m)")
    assert ax.get_xlabel() == "angle (rad)" and ax.get_ylabel() == "rate (rad/s)"
    ax = plots.action_distances({"a vs b": np.abs(np.random.default_rng(0).normal(size=100))})
    assert "distance" in ax.get_xlabel()
    plt.close("all")


def test_target_vs_achieved_draws_the_diagonal():
    table = pd.DataFrame({"target": [1.0, 1.0, 2.0, 2.0], "achieved": [0.9, 1.1, 1.5, 1.7], "policy": "p"})
    ax = plots.target_vs_achieved(table)
    diagonal = [line for line in ax.lines if line.get_label() == "achieved = target"]
    assert len(diagonal) == 1 and list(diagonal[0].get_xdata()) == list(diagonal[0].get_ydata())
    plt.close("all")


def test_with_slider_draws_the_static_figure_first():
    drawn = []
    plots.with_slider(lambda value: drawn.append(value) or plt.plot([value]), options=[1, 2, 3], value=2)
    assert drawn == [2]  # one static figure for the default value; the slider only redraws on a move
    plt.close("all")


def test_with_slider_says_in_text_what_a_static_viewer_misses(monkeypatch):
    import IPython.display

    shown = []
    monkeypatch.setattr(IPython.display, "display", lambda obj, raw=False: shown.append((obj, raw)))
    plots.with_slider(lambda value: plt.plot([value]), options=[1, 2, 3], value=2, description="tree")
    (bundle, raw), = shown
    assert raw and "application/vnd.jupyter.widget-view+json" in bundle
    assert "slider over tree (3 values)" in bundle["text/plain"] and "VBox" not in bundle["text/plain"]
    assert "shows tree = 2" in bundle["text/plain"], "the static figure is drawn at the default value, not the first"
    plt.close("all")


def test_second_scale_maps_our_references_onto_d4rls():
    # walker2d: D4RL's references are (1.63, 4592.3); with ours at (1.63 + 459.067, 4592.3), our 0 and 100 are
    # D4RL's 10 and 100, and the right axis of a plot from 0 to 100 must read 10 to 100.
    fig, ax = plt.subplots()
    ax.set_ylim(0, 100)
    right = plots.second_scale(ax, "dtp/walker2d/medium-v1", 1.63 + 459.067, 4592.3)
    fig.canvas.draw()
    assert np.allclose(right.get_ylim(), (10.0, 100.0), atol=1e-6)
    assert "D4RL" in right.get_ylabel()
    ax2 = plt.subplots()[1]
    ax2.set_ylim(10, 100)
    back = plots.second_scale(ax2, "dtp/walker2d/medium-v1", 1.63 + 459.067, 4592.3, left="d4rl")
    ax2.figure.canvas.draw()
    assert np.allclose(back.get_ylim(), (0.0, 100.0), atol=1e-6)
    with pytest.raises(ValueError, match="no references"):
        plots.second_scale(ax, "toy/line-v0", 0.0, 1.0)
    with pytest.raises(ValueError, match="left must be"):
        plots.second_scale(ax, "dtp/walker2d/medium-v1", 0.0, 1.0, left="paper")
    plt.close("all")


def test_return_scales_put_both_normalized_scores_beside_a_return_axis():
    # hopper: D4RL's references are (-20.272305, 3234.3); ours here (0, 3000). A return axis from 0 to 3000 reads
    # 0 to 100 on our scale and the D4RL scores of 0 and 3000 on the outer axis.
    fig, ax = plt.subplots()
    ax.set_ylim(0, 3000)
    ours, d4rl = plots.return_scales(ax, "dtp/hopper/medium-replay-v1", 0.0, 3000.0)
    fig.canvas.draw()
    assert np.allclose(ours.get_ylim(), (0.0, 100.0), atol=1e-6)
    low, high = paper.d4rl_references("dtp/hopper/medium-replay-v1")
    assert np.allclose(d4rl.get_ylim(), [100 * (r - low) / (high - low) for r in (0, 3000)], atol=1e-6)
    assert "our scale" in ours.get_ylabel() and "D4RL" in d4rl.get_ylabel()
    with pytest.raises(ValueError, match="no references"):
        plots.return_scales(ax, "toy/line-v0", 0.0, 1.0)
    plt.close("all")
