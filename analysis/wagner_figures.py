"""Figures of the classical (Wagner / Jones) environment, composed from :mod:`analysis.plots`.

Each ``draw_*(data, select, out, stem)`` draws what the selected rows allow and returns the
files written (none when no row matches); it never raises on partial data.
"""

from __future__ import annotations

from pathlib import Path

import matplotlib.pyplot as plt
import numpy as np
import pandas as pd
from matplotlib.lines import Line2D
from matplotlib.patches import ConnectionPatch

from . import plots
from .load import RunData
from .metrics import best_seed, training_curve
from .registry import Output, Selector, save
from .style import (
    BLACK,
    LABELS,
    MEMORY_LINESTYLES,
    PAPER_RC,
    RED,
    TEXT_WIDTH,
    WAGNER_DISTURBANCE_LINESTYLES,
    agent_label,
    agent_style,
    disturbance_label,
    is_rl,
    obs_label,
    obs_order,
    rl_cell_label,
    rl_color,
    rl_name,
    rl_order,
)

WAGNER_DISTURBANCES = ("smooth", "impulsive")
RL_TRAINING = ("smooth", "impulsive", "mixed")
PANEL = "({})"
# checkpoint evaluations keep the lift limit on, for LQG too: on impulsive episodes LQG's
# lift spikes end most of them early, so its level there is low (docs/model.md §4.4)
LQG_LEVEL_LABEL = "LQG, same episodes & limits"


def _letter(i: int) -> str:
    return PANEL.format("abcdefgh"[i])


def draw_training_curves(data: RunData, select: Selector, out: Output, stem: str) -> list[Path]:
    """Length and return vs steps, one column per training disturbance; colour = obs,
    solid memory 1 / dashed memory 2; each seed evaluated on its training disturbance."""
    ev = select(data.evaluations, "rl")
    ev = ev[ev["eval_disturbance"] == ev["disturbance"]]
    trained = set(ev["disturbance"].unique())
    columns = [d for d in WAGNER_DISTURBANCES if d in trained]
    columns += sorted(trained - set(columns))  # a user's own disturbances, after the paper's
    if not columns:
        return []
    several = ev["agent"].nunique() > 1  # e.g. TD3 and SAC: the label names the agent
    window = plots.curve_window(ev)
    with plt.rc_context(PAPER_RC):
        fig, axes = plt.subplots(
            2,
            len(columns),
            # one column: a little over half the text width, so that the legend fits
            figsize=(TEXT_WIDTH * max(len(columns) / 2, 0.62), 3.6),
            squeeze=False,
            sharex="col",
            layout="constrained",
        )
        handles = {}
        for j, dist in enumerate(columns):
            rows = ev[ev["disturbance"] == dist]
            present = list(ev["obs"].unique())
            cells = rows.groupby(["agent", "obs", "memory"], sort=True)
            for (agent, obs, memory), cell in sorted(
                cells, key=lambda g: (rl_order(g[0][0]), obs_order(g[0][1]), g[0])
            ):
                color = rl_color(agent, obs, present, several)
                ls = MEMORY_LINESTYLES.get(int(memory), "-.")
                label = f"{obs_label(obs)}, memory {int(memory)}"
                label = f"{rl_name(agent)}, {label}" if several else label
                for i, value in enumerate(("length", "return")):
                    curve = training_curve(cell, value=value, window=window)
                    plots.training_curve(curve, axes[i, j], color=color, linestyle=ls)
                handles[label] = Line2D([], [], color=color, linestyle=ls)
            level = _lqg_level(select(data.evaluations, "lqg"), dist)
            if level is not None:  # the paper's LQG on the same episodes, same lift limit
                axes[1, j].axhline(level, color=RED, linestyle=":", linewidth=1.0)
                handles[LQG_LEVEL_LABEL] = Line2D([], [], color=RED, linestyle=":", linewidth=1.0)
            axes[0, j].set_title(f"{_letter(j)} trained on {disturbance_label(dist)}")
            axes[1, j].set_xlabel(LABELS["step"])
            for i, value in enumerate(("length", "return")):
                axes[i, j].set_ylabel(LABELS[value])
                plots.step_axis(axes[i, j])
        fig.legend(
            handles.values(),
            handles.keys(),
            loc="outside upper center",
            # one panel column (0.62 of the text width): two legend columns fit inside it
            ncols=min(3 if len(columns) > 1 else 2, len(handles)),
            title=plots.curve_caption(window, narrow=len(columns) == 1),
            title_fontsize="x-small",
        )
        return save(fig, out, stem)


def _lqg_level(lqg: pd.DataFrame, dist: str) -> float | None:
    """LQG's mean return over the checkpoint-evaluation episodes of ``dist`` (the same
    episode seeds as the agents'), or None without such rows."""
    if lqg.empty:
        return None
    rows = lqg[lqg["eval_disturbance"] == dist]
    return float(rows["return"].mean()) if len(rows) else None


def _rl_groups(rl: pd.DataFrame) -> list[tuple[str, pd.DataFrame, tuple]]:
    groups = []
    several = rl[["obs", "memory"]].drop_duplicates().shape[0] > 1
    agents = rl["agent"].nunique() > 1
    for dist in RL_TRAINING:
        cells = rl[rl["disturbance"] == dist].groupby(["agent", "obs", "memory"])
        for (agent, obs, memory), rows in sorted(cells, key=lambda g: rl_order(g[0][0])):
            text = f"{rl_name(agent)} trained on\n{disturbance_label(dist)}"
            if several:
                text += f"\n({obs_label(obs)}, m{int(memory)})"
            groups.append((text, rows, rl_color(agent, obs, several=agents)))
    return groups


def draw_boxplots(data: RunData, select: Selector, out: Output, stem: str) -> list[Path]:
    """Returns of final episodes on smooth (solid) and impulsive (dotted) disturbances: no
    control, LQG, and RL trained on smooth / impulsive / mixed; whiskers at min and max."""
    labels = WAGNER_DISTURBANCES
    groups = []
    for role, agent in (("none", "none"), ("lqg", "lqg")):
        rows = select(data.episodes, role, labels)
        if len(rows):
            groups.append((agent_label(agent), rows, agent_style(agent)["color"]))
    rl = select(data.episodes, "rl", labels)
    groups += _rl_groups(rl)
    if not groups:
        return []
    with plt.rc_context(PAPER_RC):
        fig, ax = plt.subplots(figsize=(TEXT_WIDTH, 2.6), layout="constrained")
        every, where = [], []
        for i, (_, rows, color) in enumerate(groups):
            samples = [rows.loc[rows["label"] == d, "return"].to_numpy() for d in labels]
            every += samples
            where += [i - 0.2, i + 0.2]
            styles = [WAGNER_DISTURBANCE_LINESTYLES[d] for d in labels]
            plots.boxplot(
                samples, [i - 0.2, i + 0.2], ax, colors=[color] * 2, linestyles=styles, width=0.32
            )
        plots.clip_low(every, where, ax)
        ax.set_xticks(range(len(groups)), [g[0] for g in groups])
        ax.set_xlim(-0.6, len(groups) - 0.4)
        ax.set_ylabel(LABELS["return"])
        fig.legend(
            [
                Line2D([], [], color=BLACK, linestyle=WAGNER_DISTURBANCE_LINESTYLES[d])
                for d in labels
            ],
            [f"{d} episodes" for d in labels],
            loc="outside upper center",
            ncols=2,
        )
        return save(fig, out, stem)


def _episode(series: pd.DataFrame, episode_seed) -> pd.DataFrame:
    """The rows of one recorded episode (``episode_seed``, else the first one) of the first
    run, sorted by k."""
    series = series[series["run"] == series["run"].min()]
    if episode_seed is not None and (series["episode_seed"] == episode_seed).any():
        rows = series[series["episode_seed"] == episode_seed]
    else:
        rows = series[series["episode_seed"] == series["episode_seed"].min()]
    return rows.sort_values("k")


def best_rl_series(
    data: RunData, select: Selector, role: str, label: str, train: str | None = None
) -> pd.DataFrame:
    """Series of the RL run with the highest mean final return on ``label`` (among the role's
    cells trained on ``train`` when given) — the paper's "best available RL agent"."""
    ep = select(data.episodes, role, [label])
    if train is not None:
        ep = ep[ep["disturbance"] == train]
    series = select(data.series, role, [label])
    ep = ep[ep["run"].isin(series["run"].unique())]
    best = best_seed(ep)
    return series[series["run"] == best[0]] if best else series.iloc[:0]


def draw_episodes(data: RunData, select: Selector, out: Output, stem: str) -> list[Path]:
    """ḧ, α̈, c_L vs t of one smooth and one impulsive episode: no control, LQG, best RL (the
    best seed trained on that disturbance; for a non-canonical experiment without such
    cells, the best seed of any training)."""
    columns = []
    for dist in WAGNER_DISTURBANCES:
        lines = [(agent, select(data.series, agent, [dist])) for agent in ("none", "lqg")]
        rl = best_rl_series(data, select, "rl", dist, train=dist)
        if rl.empty and select.name is not None:  # a smoke sweep may train on one kind only
            rl = best_rl_series(data, select, "rl", dist)
        lines.append((str(rl["agent"].iloc[0]) if len(rl) else "td3", rl))
        lines = [(a, s) for a, s in lines if len(s)]
        if lines:
            columns.append((dist, lines))
    if not columns:
        return []
    quantities = ("h_ddot", "alpha_ddot", "c_L")
    with plt.rc_context(PAPER_RC):
        fig, axes = plt.subplots(
            3,
            len(columns),
            figsize=(TEXT_WIDTH * len(columns) / 2, 4.2),
            squeeze=False,
            sharex=True,
            layout="constrained",
        )
        for j, (dist, lines) in enumerate(columns):
            seed = lines[0][1]["episode_seed"].min()
            disturbance = _episode(lines[0][1], seed)
            plots.time_series(disturbance, "h_ddot", axes[0, j], color=BLACK)
            for agent, series in lines:
                ep = _episode(series, seed)
                style = agent_style(agent)
                for i, q in enumerate(quantities[1:], start=1):
                    plots.time_series(ep, q, axes[i, j], label=agent_label(agent), **style)
            rl_cell = rl_cell_label(lines[-1][1] if is_rl(lines[-1][0]) else None)  # its RL run
            title = f"{_letter(j)} {disturbance_label(dist)} disturbance"
            axes[0, j].set_title(title + (f"\n{rl_cell}" if rl_cell else ""))
            axes[-1, j].set_xlabel(LABELS["t"])
        handles, texts = axes[-1, 0].get_legend_handles_labels()
        fig.legend(handles, texts, loc="outside upper center", ncols=len(texts))
        return save(fig, out, stem)


def draw_step_response(data: RunData, select: Selector, out: Output, stem: str) -> list[Path]:
    """Jones' unit step response: c_L,cir with Φ(t) overlaid, and the states x̂₁, x̂₂."""
    with plt.rc_context(PAPER_RC):
        fig, axes = plt.subplots(1, 3, figsize=(TEXT_WIDTH, 1.9), layout="constrained")
        for ax, q in zip(axes, ("c_L_cir", "x1", "x2"), strict=True):
            plots.step_response(q, ax)
        axes[0].legend(loc="lower right")
        return save(fig, out, stem)


def draw_impulse_response(data: RunData, select: Selector, out: Output, stem: str) -> list[Path]:
    """c_L, α̈, α̇, α after one ḧ impulse under LQG output feedback, with the decisions at
    t_k (red ×) and the delayed lift samples they used (red ○ at t_{k−1})."""
    series = select(data.series, "lqg", ["impulse"])
    if series.empty:
        return []
    ep = _episode(series, None)
    t = ep["t"].to_numpy(float)
    tau = float(t[1] - t[0]) if len(t) > 1 else 0.1
    hit = np.flatnonzero(np.abs(ep["h_ddot"].fillna(0).to_numpy(float)) > 0)
    k0 = int(hit[0]) if hit.size else 0
    t_min, t_max = t[0] + max(0, k0 - 5) * tau, t[0] + (k0 + 20) * tau
    with plt.rc_context(PAPER_RC):
        fig, axes = plt.subplots(
            4, 1, figsize=(TEXT_WIDTH / 2, 4.6), sharex=True, layout="constrained"
        )
        for ax, q in zip(axes, ("c_L", "alpha_ddot", "alpha_dot", "alpha"), strict=True):
            plots.impulse_response(ep, q, ax, t_min=t_min, t_max=t_max, highlight_k=k0 + 1)
        _connect_delay(ep, k0 + 1, axes[0], axes[1])
        handles = [h for ax in axes[:2] for h in ax.get_legend_handles_labels()[0]]
        fig.legend(handles, [h.get_label() for h in handles], loc="outside upper center")
        axes[-1].set_xlabel(LABELS["t"])
        return save(fig, out, stem)


def _connect_delay(ep: pd.DataFrame, k: int, lift_ax, action_ax) -> None:
    """An arrow from the lift sample c_L,k−1 to the decision α̈_k that used it."""
    if not 1 <= k < len(ep):
        return
    t, c_l, a = (ep[c].to_numpy(float) for c in ("t", "c_L", "alpha_ddot"))
    arrow = ConnectionPatch(
        (t[k - 1], c_l[k - 1]),
        (t[k], a[k]),
        "data",
        "data",
        axesA=lift_ax,
        axesB=action_ax,
        arrowstyle="->",
        color=RED,
        linewidth=0.8,
    )
    action_ax.figure.add_artist(arrow)
