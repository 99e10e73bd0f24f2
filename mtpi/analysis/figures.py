"""The paper's figures from a sweep's cells (``sweep.cell_summary``): the data-scaling heatmap
(a panel per method, annotated cells) and bar plots with 95% intervals."""

from __future__ import annotations

import matplotlib.pyplot as plt
import numpy as np
import pandas as pd

ROBOT, HUMAN = "data.robot_demos", "data.human_demos"


def heatmap(
    cells: pd.DataFrame,
    method: str = "method",
    rows: str = ROBOT,
    cols: str = HUMAN,
    per_seed: pd.DataFrame | None = None,
    title: str = "",
):
    """One panel per method: success rate per (rows, cols) cell, each annotated with the rate,
    its 95% interval and the number of seeds (``per_seed``, ``scaling.per_seed_rates``: each
    seed's rate instead of the count); rows grow upwards as in the paper; a colour bar."""
    methods = list(dict.fromkeys(cells[method]))
    widths = [max(1, cells.loc[cells[method] == m, cols].nunique()) for m in methods]
    fig, axes = plt.subplots(
        1,
        len(methods),
        figsize=(1.6 * sum(widths) + 1.5, 0.9 * cells[rows].nunique() + 1.6),
        gridspec_kw={"width_ratios": widths},
        squeeze=False,
        layout="constrained",  # room for the colour bar beside the panels
    )
    row_values = sorted(cells[rows].unique())
    image = None
    for ax, m in zip(axes[0], methods, strict=True):
        sub = cells[cells[method] == m]
        col_values = sorted(sub[cols].unique())
        grid = np.full((len(row_values), len(col_values)), np.nan)
        for _, c in sub.iterrows():
            grid[row_values.index(c[rows]), col_values.index(c[cols])] = 100 * c["success_rate"]
        image = ax.imshow(grid, cmap="viridis", vmin=0, vmax=100, origin="lower", aspect="auto")
        for _, c in sub.iterrows():
            i, j = row_values.index(c[rows]), col_values.index(c[cols])
            if not c["episodes"]:
                ax.text(j, i, "-", ha="center", va="center", color="grey")
                continue
            light = c["success_rate"] < 0.6
            seeds = f"{c['seeds']} seed{'s' if c['seeds'] != 1 else ''}"
            key = (m, c[rows], c[cols])
            if per_seed is not None and key in per_seed.index:
                seeds = " ".join(f"{v:.0f}" for v in per_seed.loc[key].dropna())
            ax.text(
                j,
                i,
                f"{100 * c['success_rate']:.0f}%\n[{100 * c['ci_low']:.0f}, "
                f"{100 * c['ci_high']:.0f}]\n{seeds}",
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
    if title:
        fig.suptitle(title + ("; cells: mean [95% CI], per-seed %" if per_seed is not None else ""))
    if image is not None:
        fig.colorbar(image, ax=axes[0].tolist(), fraction=0.03, pad=0.02, label="success (%)")
    return fig


def scaling_figure(rates: pd.DataFrame, title: str = ""):
    """Three panels from per-seed rates (``scaling.per_seed_rates``: (method, robot, human) x
    seed, points): MT-π (H+R) - MT-π (R) at each robot count (mean and per-seed differences);
    MT-π's success against human demos per robot count; and against robot demos, MT-π at each
    human count beside DP and ACT (dots: seeds, lines: their mean)."""
    mt = rates.loc["MT-π"]
    robots = sorted(mt.index.get_level_values(0).unique())
    humans = sorted(mt.index.get_level_values(1).unique())
    fig, (a, b, c) = plt.subplots(1, 3, figsize=(17, 4.2), layout="constrained")
    gain = np.full((len(robots), len(humans) - 1), np.nan)
    for i, r in enumerate(robots):
        for j, h in enumerate(humans[1:]):
            if (r, h) in mt.index and (r, 0) in mt.index:
                d = (mt.loc[(r, h)] - mt.loc[(r, 0)]).dropna()
                if len(d):
                    gain[i, j] = d.mean()
                    a.text(j, i, f"{d.mean():+.0f}\n" + " ".join(f"{v:+.0f}" for v in d),
                           ha="center", va="center", fontsize=8)  # fmt: skip
    image = a.imshow(gain, cmap="RdBu", vmin=-100, vmax=100, origin="lower", aspect="auto")
    a.set_xticks(range(len(humans) - 1), [str(h) for h in humans[1:]])
    a.set_yticks(range(len(robots)), [str(r) for r in robots])
    a.set(xlabel="human demos", ylabel="robot demos", title="MT-π (H+R) - MT-π (R), points")
    fig.colorbar(image, ax=a, fraction=0.05, label="points (seed mean; per seed below)")
    colours = plt.cm.viridis(np.linspace(0, 0.85, max(len(robots), len(humans))))
    x = {h: k for k, h in enumerate(humans)}  # human counts on an even axis (0 included)
    for colour, r in zip(colours, robots, strict=False):
        cell = mt.loc[r] if r in mt.index.get_level_values(0) else None
        if cell is None:
            continue
        xs = [x[h] for h in cell.index]
        b.plot(xs, cell.mean(axis=1), "-o", color=colour, label=f"{r} robot")
        for s in cell.columns:
            b.scatter(xs, cell[s], color=colour, s=10, alpha=0.5)
    b.set_xticks(range(len(humans)), [str(h) for h in humans])
    b.set(xlabel="human demos", ylabel="success (%)", ylim=(-3, 103), title="MT-π, per robot count")
    b.legend(fontsize=8, loc="center left", bbox_to_anchor=(1.02, 0.5))
    for colour, h in zip(colours, humans, strict=False):
        cell = mt.xs(h, level=1)
        c.plot(cell.index, cell.mean(axis=1), "-o", color=colour, label=f"MT-π, {h} human")
        for s in cell.columns:
            c.scatter(cell.index, cell[s], color=colour, s=10, alpha=0.5)
    for style, m in (("--s", "DP"), (":^", "ACT")):
        if m in rates.index.get_level_values(0):
            cell = rates.loc[m].xs(0, level=1)
            c.plot(cell.index, cell.mean(axis=1), style, color="grey" if m == "DP" else "black",
                   label=m)  # fmt: skip
    c.set_xscale("log", base=2)
    c.set_xticks(robots, [str(r) for r in robots])
    c.set(xlabel="robot demos", ylabel="success (%)", ylim=(-3, 103), title="against robot demos")
    c.legend(fontsize=8, loc="center left", bbox_to_anchor=(1.02, 0.5))  # beside: no data hidden
    if title:
        fig.suptitle(title)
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
