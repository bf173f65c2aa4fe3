"""Plots the notebooks share. Each returns the matplotlib Axes it drew on."""

import matplotlib.pyplot as plt
import numpy as np
import pandas as pd
import seaborn as sns


def feature_importance(policy, ax=None, title=None):
    """Horizontal bar chart of a fitted policy's gain importance, largest first."""
    ax = ax or plt.subplots(figsize=(5, 0.45 * len(policy.feature_names_) + 1))[1]
    table = pd.DataFrame({"feature": policy.feature_names_, "importance": policy.feature_importances_})
    table = table.sort_values("importance", ascending=False)
    sns.barplot(data=table, x="importance", y="feature", ax=ax, color="tab:green")
    ax.set_xlabel("share of total gain (XGBoost 'gain' importance)")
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
            ax.axvline(value, color=colour, linestyle="--", label=f"{label} ({value:.0f})")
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
