"""The paper's figures from a sweep's cells (``sweep.cell_summary``): the data-scaling heatmap
(a panel per method, annotated cells) and bar plots with 95% intervals."""

from __future__ import annotations

import matplotlib.pyplot as plt
import numpy as np
import pandas as pd

ROBOT, HUMAN = "data.robot_demos", "data.human_demos"


def heatmap(cells: pd.DataFrame, method: str = "method", rows: str = ROBOT, cols: str = HUMAN):
    """One panel per method: success rate per (rows, cols) cell, each annotated with the rate,
    its 95% interval and the number of seeds; rows grow upwards as in the paper."""
    methods = list(dict.fromkeys(cells[method]))
    widths = [max(1, cells.loc[cells[method] == m, cols].nunique()) for m in methods]
    fig, axes = plt.subplots(
        1,
        len(methods),
        figsize=(1.6 * sum(widths) + 1.5, 0.9 * cells[rows].nunique() + 1.6),
        gridspec_kw={"width_ratios": widths},
        squeeze=False,
    )
    row_values = sorted(cells[rows].unique())
    for ax, m in zip(axes[0], methods, strict=True):
        sub = cells[cells[method] == m]
        col_values = sorted(sub[cols].unique())
        grid = np.full((len(row_values), len(col_values)), np.nan)
        for _, c in sub.iterrows():
            grid[row_values.index(c[rows]), col_values.index(c[cols])] = c["success_rate"]
        ax.imshow(grid, cmap="viridis", vmin=0, vmax=1, origin="lower", aspect="auto")
        for _, c in sub.iterrows():
            i, j = row_values.index(c[rows]), col_values.index(c[cols])
            if not c["episodes"]:
                ax.text(j, i, "-", ha="center", va="center", color="grey")
                continue
            light = c["success_rate"] < 0.6
            ax.text(
                j,
                i,
                f"{100 * c['success_rate']:.0f}%\n[{100 * c['ci_low']:.0f}, "
                f"{100 * c['ci_high']:.0f}]\n{c['seeds']} seed{'s' if c['seeds'] != 1 else ''}",
                ha="center",
                va="center",
                fontsize=8,
                color="white" if light else "black",
            )
        ax.set_xticks(range(len(col_values)), [str(v) for v in col_values])
        ax.set_yticks(range(len(row_values)), [str(v) for v in row_values])
        ax.set_xlabel("human demos")
        ax.set_title(m)
    axes[0][0].set_ylabel("robot demos")
    fig.tight_layout()
    return fig


def bars(cells: pd.DataFrame, x: str, hue: str | None = None, title: str = ""):
    """Success rate per ``x`` (grouped by ``hue``) with the cell's 95% interval (``cell_summary``:
    seed-aware; one seed: Wilson) as error bars."""
    hues = list(dict.fromkeys(cells[hue])) if hue else [None]
    xs = list(dict.fromkeys(cells[x]))
    width = 0.8 / len(hues)
    fig, ax = plt.subplots(figsize=(1.2 * len(xs) * max(1, len(hues) / 2) + 2, 3.2))
    for k, h in enumerate(hues):
        sub = cells if h is None else cells[cells[hue] == h]
        pos = [xs.index(v) + (k - (len(hues) - 1) / 2) * width for v in sub[x]]
        rate = sub["success_rate"].to_numpy()
        err = np.vstack([rate - sub["ci_low"].to_numpy(), sub["ci_high"].to_numpy() - rate])
        ax.bar(pos, rate, width, yerr=err, capsize=3, label=None if h is None else str(h))
    ax.set_xticks(range(len(xs)), ["-" if pd.isna(v) else str(v) for v in xs])  # - : none
    ax.set_ylim(0, 1.05)
    ax.set_ylabel("success (95% CI)")
    ax.set_xlabel(x)
    ax.set_title(title)
    if hue:
        ax.legend(title=hue, fontsize=8, loc="upper left", bbox_to_anchor=(1.0, 1.0))
    fig.tight_layout()
    return fig
