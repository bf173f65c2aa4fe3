"""Plots the notebooks share. Each returns the matplotlib Axes it drew on."""

import matplotlib.pyplot as plt
import numpy as np
import pandas as pd
import seaborn as sns


def feature_importance(policy, ax=None, title=None):
    """Horizontal bar chart of a fitted policy's gain importance (XGBoost's ``gain``: the mean gain of the splits
    on each feature, normalised to sum to 1), largest first."""
    ax = ax or plt.subplots(figsize=(5, 0.45 * len(policy.feature_names_) + 1))[1]
    table = pd.DataFrame({"feature": policy.feature_names_, "importance": policy.feature_importances_})
    table = table.sort_values("importance", ascending=False)
    sns.barplot(data=table, x="importance", y="feature", ax=ax, color="tab:green")
    ax.set_xlabel("gain importance (mean gain per split, normalised)")
    ax.set_ylabel("")
    ax.set_title(title or f"What {type(policy).__name__} splits on ({policy.env_id_})")
    return ax


def episode_returns(dataset, ax=None, title=None):
    """Histogram of the dataset's episode returns, with the random and expert references."""
    ax = ax or plt.subplots(figsize=(6, 3))[1]
    sns.histplot(dataset.episode_returns(), bins=30, ax=ax, color="tab:blue")
    for value, label, colour in ((dataset.ref_min_score, "random", "tab:red"),
                                 (dataset.ref_max_score, "expert", "tab:green")):
        if value is not None:
            shown = f"{value:,.0f}" if abs(value) >= 100 else f"{value:.3g}"   # laps: 1.15, not 1
            ax.axvline(value, color=colour, linestyle="--", label=f"{label} ({shown})")
    ax.set_xlabel("episode return")
    ax.set_ylabel("episodes")
    ax.set_title(title or f"{dataset.dataset_id}: returns of the demonstrations")
    ax.legend()
    return ax


def score_bars(table, x="policy", y="eval/return_mean", hue=None, ax=None, title=None, reference=None):
    """Bar chart of evaluation results from a DataFrame, with optional reference lines {label: value}."""
    ax = ax or plt.subplots(figsize=(6, 3))[1]
    sns.barplot(data=table, x=x, y=y, hue=hue, ax=ax)
    for label, value in (reference or {}).items():
        ax.axhline(value, linestyle="--", color="gray")
        ax.annotate(label, (ax.get_xlim()[1], value), ha="right", va="bottom", color="gray")
    ax.set_title(title or y)
    return ax


def ours_vs_paper(table, ax=None, title=None):
    """Grouped bars of our normalized scores (± std over seeds) with the paper's as markers.

    ``table`` has one row per (``dataset``, ``algorithm``) with columns
    ``score``, ``score_std`` and ``paper`` (the paper's score on D4RL, or NaN).
    """
    datasets = list(dict.fromkeys(table["dataset"]))
    algorithms = list(dict.fromkeys(table["algorithm"]))
    ax = ax or plt.subplots(figsize=(max(6, 0.9 * len(datasets)), 3.5))[1]
    width = 0.8 / len(algorithms)
    colours = sns.color_palette("deep", len(algorithms))
    for index, (algorithm, colour) in enumerate(zip(algorithms, colours)):
        rows = table[table["algorithm"] == algorithm].set_index("dataset").reindex(datasets)
        x = np.arange(len(datasets)) + (index - (len(algorithms) - 1) / 2) * width
        ax.bar(x, rows["score"], width, yerr=rows["score_std"].fillna(0), color=colour, capsize=2,
               label=f"{algorithm} (ours)")
        ax.scatter(x, rows["paper"], marker="D", color="black", s=14, zorder=3,
                   label="paper, D4RL data" if index == 0 else None)
    ax.axhline(100, color="gray", linestyle=":", linewidth=1)
    ax.set_xticks(np.arange(len(datasets)), datasets, rotation=45, ha="right")
    ax.set_ylabel("normalized score (100 = expert)")
    ax.set_title(title or "Our data (bars) and the paper's D4RL numbers (diamonds)")
    ax.legend(fontsize=8, ncol=len(algorithms) + 1)
    return ax


def score_curve(table, x, hue=None, y="score", ax=None, title=None, xlabel=None):
    """Mean score (± std over seeds) against a setting ``x``, one line per ``hue``."""
    ax = ax or plt.subplots(figsize=(6, 3.5))[1]
    sns.lineplot(data=table, x=x, y=y, hue=hue, marker="o", errorbar="sd", ax=ax)
    ax.set_xlabel(xlabel or x)
    ax.set_ylabel("normalized score (100 = expert)")
    ax.set_title(title or f"{y} against {x}")
    return ax


def _d4rl_references(dataset_id):
    """D4RL's (random, expert) returns for the task of ``dataset_id``; ValueError where D4RL has none."""
    from .experiments.paper import d4rl_references

    references = d4rl_references(dataset_id)
    if references is None:
        raise ValueError(f"D4RL has no references for {dataset_id!r}")
    return references


def _score_and_return(low, high):
    """``(return -> normalized score, score -> return)`` for the references ``low`` (random) and ``high``
    (expert): the normalisation and its inverse, as a secondary axis wants them."""
    from .dataset import normalized_score

    return (lambda returns: normalized_score(returns, low, high),
            lambda score: low + np.asarray(score) / 100.0 * (high - low))


def second_scale(ax, dataset_id, ref_min_score, ref_max_score, left="ours"):
    """Add a right-hand y axis in the other normalized scale to an Axes whose y is one robot's score.

    Both scales are affine in the episode return R: ours is 100 (R - R_random) / (R_expert - R_random) with the
    dataset's own references (``ref_min_score``, ``ref_max_score``); D4RL's is the same
    with D4RL's published references for the task (``experiments.paper.d4rl_references``). A score on one scale
    therefore fixes it on the other, and the right axis is exact, but only while every line of the plot is on
    one task's data (one robot). ``left`` is the scale the Axes already shows: ``"ours"`` or ``"d4rl"``.
    Returns the secondary Axes.
    """
    if left not in ("ours", "d4rl"):
        raise ValueError(f"left must be 'ours' or 'd4rl', not {left!r}")
    our_score, our_return = _score_and_return(ref_min_score, ref_max_score)
    d4rl_score, d4rl_return = _score_and_return(*_d4rl_references(dataset_id))

    def ours_to_d4rl(score):
        return d4rl_score(our_return(score))

    def d4rl_to_ours(score):
        return our_score(d4rl_return(score))

    functions = (ours_to_d4rl, d4rl_to_ours) if left == "ours" else (d4rl_to_ours, ours_to_d4rl)
    secondary = ax.secondary_yaxis("right", functions=functions)
    secondary.set_ylabel("normalized score, " + ("D4RL's scale" if left == "ours" else "our scale"))
    return secondary


def return_scales(ax, dataset_id, ref_min_score, ref_max_score):
    """Add two right-hand y axes, both normalized scores, to an Axes whose y is one robot's episode return.

    The inner right axis is our scale, ``100 (R - ref_min_score) / (ref_max_score - ref_min_score)``; the outer one
    is D4RL's, with its published references for the task (``experiments.paper.d4rl_references``). Both are
    affine in R, so they are exact for every line of the plot while all are on one task's data. Returns
    ``(our_axis, d4rl_axis)``.
    """
    references = _d4rl_references(dataset_id)
    ours = ax.secondary_yaxis("right", functions=_score_and_return(ref_min_score, ref_max_score))
    ours.set_ylabel("normalized score, our scale")
    d4rl = ax.secondary_yaxis(1.16, functions=_score_and_return(*references))   # a little further right
    d4rl.set_ylabel("normalized score, D4RL's scale")
    return ours, d4rl


# ----------------------------------------------------------------------------- explainability

def tree(policy, index=0, max_depth=None, ax=None, title=None):
    """Draw one weak policy (tree ``index`` of the booster) with the policy's feature names.

    Each split reads ``feature < threshold``: "yes" goes left, "no" right. A leaf shows the
    value this tree adds to the ensemble's output (for CartPole: log-odds of pushing right).
    ``max_depth`` stops drawing below that depth (the cut branches end in "...").
    """
    frame = policy.model_.get_booster().trees_to_dataframe()
    nodes = frame[frame["Tree"] == index].set_index("ID")
    if nodes.empty:
        raise ValueError(f"tree index {index} out of range (the model has {frame['Tree'].nunique()} trees)")
    names = dict(enumerate(policy.feature_names_))
    positions, cut, next_leaf = {}, set(), [0]

    def place(node_id, depth):  # leaves left to right, a parent centred over its children
        node = nodes.loc[node_id]
        if node["Feature"] == "Leaf" or (max_depth is not None and depth >= max_depth):
            positions[node_id] = (next_leaf[0], -depth)
            next_leaf[0] += 1
            if node["Feature"] != "Leaf":
                cut.add(node_id)
        else:
            place(node["Yes"], depth + 1)
            place(node["No"], depth + 1)
            positions[node_id] = ((positions[node["Yes"]][0] + positions[node["No"]][0]) / 2, -depth)

    place(f"{index}-0", 0)
    width = max(next_leaf[0], 2)
    depth = -min(y for _, y in positions.values())
    ax = ax or plt.subplots(figsize=(min(1.6 * width, 22), 1.3 * depth + 1.5))[1]
    for node_id, (x, y) in positions.items():
        node = nodes.loc[node_id]
        if node["Feature"] == "Leaf":
            label, colour = f"leaf\n{node['Gain']:+.3f}", "#d8ecd4" if node["Gain"] >= 0 else "#f4d6d2"
        elif node_id in cut:
            label, colour = "...", "#eeeeee"
        else:
            label, colour = f"{_feature_name(node['Feature'], names)}\n< {node['Split']:.3g}", "#dde6f4"
        ax.text(x, y, label, ha="center", va="center", fontsize=8,
                bbox=dict(boxstyle="round", facecolor=colour, edgecolor="gray"))
        if node["Feature"] != "Leaf" and node_id not in cut:
            for child, edge in ((node["Yes"], "yes"), (node["No"], "no")):
                cx, cy = positions[child]
                ax.plot([x, cx], [y - 0.18, cy + 0.18], color="gray", linewidth=0.8, zorder=0)
                ax.text((x + cx) / 2, (y + cy) / 2, edge, fontsize=7, color="dimgray", ha="center")
    ax.set_xlim(-0.7, width - 0.3)
    ax.set_ylim(-depth - 0.6, 0.6)
    ax.axis("off")
    ax.set_title(title or f"Tree {index} of {type(policy).__name__} on {policy.dataset_id_}")
    return ax


def _feature_name(feature, names):
    """XGBoost calls features f0, f1, ... unless it was given names."""
    if feature.startswith("f") and feature[1:].isdigit():
        return names.get(int(feature[1:]), feature)
    return feature


def action_map(x_values, y_values, actions, xlabel, ylabel, colorbar_label, ax=None, title=None,
               discrete=False):
    """Colour map of a policy's action over a 2-D grid of two observation entries.

    ``actions`` has shape (len(y_values), len(x_values)). Discrete actions get two colours
    and the decision boundary as a black line; continuous ones a diverging colour scale.
    """
    ax = ax or plt.subplots(figsize=(5.5, 4))[1]
    cmap = "coolwarm"
    limit = np.abs(actions).max() or 1.0
    mesh = ax.pcolormesh(x_values, y_values, actions, cmap=cmap, shading="auto",
                         vmin=0 if discrete else -limit, vmax=1 if discrete else limit)
    if discrete:
        ax.contour(x_values, y_values, actions, levels=[0.5], colors="black", linewidths=1.5)
    colorbar = plt.colorbar(mesh, ax=ax, label=colorbar_label)
    if discrete:
        colorbar.set_ticks([0, 1])
    ax.set_xlabel(xlabel)
    ax.set_ylabel(ylabel)
    ax.set_title(title or colorbar_label)
    return ax


def action_distances(distances, ax=None, title=None, unit=""):
    """Overlaid histograms of per-state action distances, one per entry of ``{label: distances}``."""
    ax = ax or plt.subplots(figsize=(6.5, 3.5))[1]
    table = pd.concat([pd.DataFrame({"distance": np.asarray(values), "pair": label})
                       for label, values in distances.items()], ignore_index=True)
    sns.histplot(data=table, x="distance", hue="pair", bins=50, element="step", stat="density",
                 common_norm=False, ax=ax)
    ax.set_xlabel(f"Euclidean distance between actions{unit}")
    ax.set_ylabel("density")
    ax.set_title(title or "How far apart the actions are, state by state")
    return ax


def target_vs_achieved(table, ax=None, title=None, hue="policy"):
    """Achieved episode return (mean ± std) against the target return, with the diagonal.

    ``table`` has columns ``target``, ``achieved`` (one row per episode) and ``hue``.
    """
    ax = ax or plt.subplots(figsize=(5.5, 4.5))[1]
    sns.lineplot(data=table, x="target", y="achieved", hue=hue, marker="o", errorbar="sd", ax=ax)
    low = min(table["target"].min(), table["achieved"].min())
    high = max(table["target"].max(), table["achieved"].max())
    ax.plot([low, high], [low, high], color="gray", linestyle="--", linewidth=1, label="achieved = target")
    ax.set_xlabel("target return given at reset")
    ax.set_ylabel("achieved episode return\n(line: mean; band: sd over episodes)")
    ax.set_title(title or "Does the policy return what it is asked for?")
    ax.legend(fontsize=8)
    return ax


def with_slider(draw, options, value, description="value"):
    """Draw ``draw(value)`` now, then add a slider that redraws it for the other ``options``.

    The first figure is a plain matplotlib figure, so a saved or headless run keeps it;
    the slider (ipywidgets) only appears in a live Jupyter front end, and each move
    redraws below it. Returns the slider, or None when ipywidgets is missing.
    """
    draw(value)
    plt.show()
    try:
        import ipywidgets as widgets
        from IPython.display import display
    except ImportError:
        return None
    slider = widgets.SelectionSlider(options=list(options), value=value, description=description,
                                     continuous_update=False)
    output = widgets.Output()

    def redraw(change):
        with output:
            output.clear_output(wait=True)
            draw(change["new"])
            plt.show()

    slider.observe(redraw, names="value")
    # A viewer without a live kernel (GitHub, nbviewer, a saved file) shows the text fallback, not the widget:
    # make it say what is missing instead of the widget's repr.
    bundle = widgets.VBox([slider, output])._repr_mimebundle_()
    bundle["text/plain"] = (f"[A slider over {description} ({len(slider.options)} values) appears here when the "
                            f"notebook runs in Jupyter; the figure above shows {description} = {value}.]")
    display(bundle, raw=True)
    return slider


def maze_paths(maze, paths, ax=None, title=None, goal_cell=None, labels=None):
    """Walls of a maze2d maze (grey squares) with (x, y) paths drawn over them.

    ``paths`` is a list of arrays of shape (T, 2) in m; each starts at a dot.
    """
    from .demonstrators.maze2d import GOAL_CELLS, cell_centre, maze_map

    layout = np.array(maze_map(maze)) == 1
    rows, cols = layout.shape
    ax = ax or plt.subplots(figsize=(cols * 0.45 + 1, rows * 0.45 + 0.5))[1]
    ax.imshow(layout, cmap="Greys", vmin=0, vmax=1.6, extent=(-cols / 2, cols / 2, -rows / 2, rows / 2))
    colours = sns.color_palette("husl", max(len(paths), 1))
    for index, (path, colour) in enumerate(zip(paths, colours)):
        ax.plot(path[:, 0], path[:, 1], color=colour, linewidth=1, label=labels[index] if labels else None)
        ax.plot(*path[0], "o", color=colour, markersize=4)
    goal = cell_centre(maze, GOAL_CELLS[maze] if goal_cell is None else goal_cell)
    ax.add_patch(plt.Circle(goal, 0.45, color="red", alpha=0.3, label="goal (reward 1 inside)"))
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    ax.set_title(title or f"maze2d {maze}")
    if labels:
        ax.legend(fontsize=7, loc="upper right")
    return ax
