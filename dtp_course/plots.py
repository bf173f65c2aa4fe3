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
