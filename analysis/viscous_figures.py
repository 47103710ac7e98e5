"""Figures and the Table of the viscous environment, composed from :mod:`analysis.plots`.

Each ``draw_*(data, select, out, stem)`` draws what the selected rows allow and returns the
files written (none when no row matches); it never raises on partial data.
"""

from __future__ import annotations

from pathlib import Path

import matplotlib.pyplot as plt
import numpy as np
import pandas as pd
from matplotlib import patheffects
from matplotlib.lines import Line2D

from . import convergence as cv
from . import plots
from .load import RunData, load_vorticity
from .metrics import best_seed, training_curve
from .registry import Output, Selector, save
from .style import (
    BLACK,
    DARK_GREY,
    LABELS,
    PAPER_RC,
    PULSE_LINESTYLES,
    TEXT_WIDTH,
    agent_label,
    agent_style,
    disturbance_label,
    gain_of,
    is_rl,
    obs_label,
    obs_order,
    rl_cell_label,
    rl_color,
    rl_name,
    rl_order,
)
from .tables import TABLE_METRICS, viscous_table, viscous_table_text, write_table
from .wagner_figures import _episode, _letter, best_rl_series

PULSES = ("one_pulse", "two_pulses", "three_pulses")
DETERMINISTIC = ("representative", "extreme")
RL_OBS = ("no_wake", "pressure")


def draw_training_curves(data: RunData, select: Selector, out: Output, stem: str) -> list[Path]:
    """Return vs steps per training disturbance (one, two pulses); colour = obs, line style =
    evaluation disturbance (one solid, two dashed, three dotted)."""
    ev = select(data.evaluations, "rl")
    columns = [d for d in ("one_pulse", "two_pulses") if (ev["disturbance"] == d).any()]
    if not columns:
        return []
    window = plots.curve_window(ev)
    with plt.rc_context(PAPER_RC):
        fig, axes = plt.subplots(
            1,
            len(columns),
            figsize=(TEXT_WIDTH * len(columns) / 2, 2.3),
            squeeze=False,
            sharey=True,
            layout="constrained",
        )
        present = sorted(ev["obs"].unique(), key=obs_order)
        several = ev["agent"].nunique() > 1  # e.g. TD3 and SAC: SAC's lines a darker shade
        for j, dist in enumerate(columns):
            ax = axes[0, j]
            rows = ev[ev["disturbance"] == dist]
            cells = rows.groupby(["agent", "obs", "eval_disturbance"], sort=True)
            for (agent, obs, evd), cell in cells:
                curve = training_curve(cell, value="return", window=window)
                plots.training_curve(
                    curve,
                    ax,
                    color=rl_color(agent, obs, present, several),
                    linestyle=PULSE_LINESTYLES.get(evd, "-."),
                )
            ax.set_title(f"{_letter(j)} trained on {disturbance_label(dist)}")
            ax.set_xlabel(LABELS["step"])
            plots.step_axis(ax)
        axes[0, 0].set_ylabel(LABELS["return"])
        obs_present = present
        evd_present = [d for d in PULSES if (ev["eval_disturbance"] == d).any()]
        pairs = sorted(
            set(zip(ev["agent"], ev["obs"], strict=True)),
            key=lambda p: (rl_order(p[0]), obs_order(p[1])),
        )
        if not several:
            pairs = [(str(ev["agent"].iloc[0]), o) for o in obs_present]
        handles = [Line2D([], [], color=rl_color(a, o, present, several)) for a, o in pairs]
        handles += [Line2D([], [], color=BLACK, linestyle=PULSE_LINESTYLES[d]) for d in evd_present]
        texts = [f"{rl_name(a)}, {obs_label(o)}" if several else obs_label(o) for a, o in pairs]
        texts += [f"eval. {disturbance_label(d)}" for d in evd_present]
        fig.legend(
            handles,
            texts,
            loc="outside upper center",
            ncols=len(handles),
            title=plots.curve_caption(window),
            title_fontsize="x-small",
        )
        return save(fig, out, stem)


def _controllers(episodes: pd.DataFrame) -> list[tuple[str, pd.DataFrame, dict]]:
    """(label, rows, style) per controller: none, P by gain, RL by obs."""
    out = []
    learnt = episodes["agent"].map(is_rl).astype(bool)
    base = episodes[~learnt]
    for agent in sorted(base["agent"].unique(), key=lambda a: (gain_of(a) or -1.0, a)):
        out.append((agent_label(agent), base[base["agent"] == agent], agent_style(agent)))
    rl = episodes[learnt]
    present = sorted(rl["obs"].unique(), key=obs_order)
    several = rl["agent"].nunique() > 1
    for agent in sorted(rl["agent"].unique(), key=rl_order):
        for obs in present:
            rows = rl[(rl["agent"] == agent) & (rl["obs"] == obs)]
            if rows.empty:
                continue
            style = {"color": rl_color(agent, obs, present, several)}
            name = rl_name(agent)
            text = f"{name} with\npressure" if obs == "pressure" else f"{name}\n{obs_label(obs)}"
            out.append((text, rows, style))
    return out


def draw_boxplots(data: RunData, select: Selector, out: Output, stem: str) -> list[Path]:
    """Return and ‖c_L‖₁ over the random one/two/three-pulse episodes (solid/dashed/dotted):
    no control, P (4 gains), RL without/with pressure trained on two pulses."""
    ep = pd.concat(
        [select(data.episodes, "baselines", PULSES), select(data.episodes, "rl", PULSES)]
    )
    if ep.empty:
        return []
    groups = _controllers(ep)
    with plt.rc_context(PAPER_RC):
        fig, axes = plt.subplots(2, 1, figsize=(TEXT_WIDTH, 3.8), sharex=True, layout="constrained")
        for ax, value in zip(axes, ("return", "cl_l1"), strict=True):
            every, where = [], []
            for i, (_, rows, style) in enumerate(groups):
                samples = [rows.loc[rows["label"] == d, value].to_numpy() for d in PULSES]
                every += samples
                where += [i - 0.27, i, i + 0.27]
                plots.boxplot(
                    samples,
                    [i - 0.27, i, i + 0.27],
                    ax,
                    colors=[style["color"]] * 3,
                    linestyles=[PULSE_LINESTYLES[d] for d in PULSES],
                    width=0.22,
                )
            if value == "return":
                plots.clip_low(every, where, ax)
            ax.set_ylabel(LABELS[value])
        axes[1].set_xticks(range(len(groups)), [g[0] for g in groups])
        axes[1].set_xlim(-0.6, len(groups) - 0.4)
        axes[0].legend(
            [Line2D([], [], color=BLACK, linestyle=PULSE_LINESTYLES[d]) for d in PULSES],
            [disturbance_label(d) for d in PULSES],
            loc="lower right",
            ncols=3,
        )
        return save(fig, out, stem)


def draw_table(data: RunData, select: Selector, out: Output, stem: str) -> list[Path]:
    """The viscous Table (Markdown, LaTeX, CSV) with the paper's values beside ours."""
    ep = pd.concat(
        [
            select(data.episodes, "baselines", DETERMINISTIC),
            select(data.episodes, "rl", DETERMINISTIC),
        ]
    )
    if ep.empty:
        return []
    table = viscous_table(ep)
    conv = cv.convergence_table(cv.convergence_frame(select(data.episodes, "convergence")))
    if not conv.empty:
        found = cv.verdicts(conv)
        for metric in TABLE_METRICS:
            table[f"{metric}_verdict"] = [
                found.get((e, r, metric), "")
                for e, r in zip(table["episode"], table["row"], strict=True)
            ]
    text, latex = viscous_table_text(table)
    return write_table(text, table, out.dir, stem, latex_headers=latex)


def draw_convergence(data: RunData, select: Selector, out: Output, stem: str) -> list[Path]:
    """‖c_L‖₁ and return against Δx per controller (colour) and episode (column): the
    paper's box (lines), the larger box at Δx = 0.015 (squares), the Richardson
    extrapolation at Δx = 0 where the sequence is monotone (open circles), the paper's value
    at its Δx = 0.015 (stars). Writes the convergence table (``<stem>.md``, ``.csv``) too."""
    frame = cv.convergence_frame(select(data.episodes, "convergence"))
    if frame.empty:
        return []
    table = cv.convergence_table(frame)
    files = write_table(cv.convergence_text(table), table, out.dir, stem, formats=("md", "csv"))
    episodes = [e for e in cv.EPISODES if (frame["episode"] == e).any()]
    metrics = ("cl_l1", "return")
    with plt.rc_context(PAPER_RC):
        fig, axes = plt.subplots(
            2,
            len(episodes),
            figsize=(TEXT_WIDTH * max(2, len(episodes)) / 2, 4.2),
            squeeze=False,
            layout="constrained",
        )
        for j, episode in enumerate(episodes):
            for i, metric in enumerate(metrics):
                ax = axes[i, j]
                for agent in cv.AGENTS:
                    rows = frame[(frame["episode"] == episode) & (frame["agent"] == agent)]
                    if rows.empty:
                        continue
                    style = agent_style(agent)
                    color = style["color"]
                    small = rows[~rows["big_box"]].sort_values("dx")
                    ax.plot(
                        small["dx"], small[metric], marker=".", label=agent_label(agent), **style
                    )
                    big = rows[rows["big_box"]]
                    ax.plot(big["dx"] + 2e-4, big[metric], "s", mfc="none", color=color, ms=4)
                    row = table[
                        (table["episode"] == episode)
                        & (table["agent"] == agent)
                        & (table["metric"] == metric)
                    ]
                    if len(row) and np.isfinite(row["extrapolated"].iloc[0]):
                        ax.plot([0.0], row["extrapolated"], "o", mfc="none", color=color, ms=4)
                    paper = cv.PAPER_TABLE[(cv.EPISODES[episode], agent)][metric][0]
                    ax.plot([cv.PAPER_DX - 2e-4], [paper], "*", color=color, ms=6)
                ax.set_xlim(-0.0008, 0.0165)
                ticks = [0.0, *sorted(frame["dx"].unique())]
                ax.set_xticks(ticks, [f"{t:.4g}" for t in ticks])
                ax.set_ylabel(LABELS[metric])
                if i == 0:
                    title = disturbance_label(episode)
                    ax.set_title(f"{_letter(j)} {title} episode")
                else:
                    ax.set_xlabel(r"$\Delta x$ [$c$]")
        handles, texts = axes[0, 0].get_legend_handles_labels()
        marks = [
            Line2D([], [], color=BLACK, marker="*", ls="none", ms=6),
            Line2D([], [], color=BLACK, marker="s", mfc="none", ls="none", ms=4),
            Line2D([], [], color=BLACK, marker="o", mfc="none", ls="none", ms=4),
        ]
        handles += marks
        texts += ["paper", "larger box", r"Richardson ($\Delta x \to 0$, $0.5 \leq p \leq 4$)"]
        fig.legend(handles, texts, loc="outside upper center", ncols=4)
        return files + save(fig, out, stem)


def draw_episodes(data: RunData, select: Selector, out: Output, stem: str) -> list[Path]:
    """α̈, α, c_L vs t of the representative and extreme episodes: none, P ×4, best RL."""
    columns = []
    for label in DETERMINISTIC:
        base = select(data.series, "baselines", [label])
        lines = [
            (a, base[base["agent"] == a])
            for a in sorted(base["agent"].unique(), key=lambda a: gain_of(a) or -1)
        ]
        rl = best_rl_series(data, select, "rl", label)
        lines += [(str(rl["agent"].iloc[0]), rl)] if len(rl) else []
        if lines:
            columns.append((label, lines))
    if not columns:
        return []
    with plt.rc_context(PAPER_RC):
        fig, axes = plt.subplots(
            3,
            len(columns),
            figsize=(TEXT_WIDTH * len(columns) / 2, 4.2),
            squeeze=False,
            sharex=True,
            layout="constrained",
        )
        for j, (label, lines) in enumerate(columns):
            for agent, series in lines:
                ep = _episode(series, None)
                style = agent_style(agent)
                for i, q in enumerate(("alpha_ddot", "alpha", "c_L")):
                    plots.time_series(ep, q, axes[i, j], label=agent_label(agent), **style)
            rl_cell = rl_cell_label(lines[-1][1] if is_rl(lines[-1][0]) else None)  # its RL run
            title = f"{_letter(j)} {disturbance_label(label)} episode"
            axes[0, j].set_title(title + (f"\n{rl_cell}" if rl_cell else ""))
            axes[-1, j].set_xlabel(LABELS["t"])
        handles, texts = axes[-1, 0].get_legend_handles_labels()
        fig.legend(handles, texts, loc="outside upper center", ncols=len(texts))
        return save(fig, out, stem)


def _best_vorticity_run(
    data: RunData, select: Selector, label: str
) -> tuple[str | None, dict[str, np.ndarray] | None]:
    """The best RL run among those with readable snapshots of ``label``, and its snapshots
    (each file is read once)."""
    ep = select(data.episodes, "rl", [label])
    snaps = {r: v for r in ep["run"].unique() if (v := load_vorticity(r, label)) is not None}
    best = best_seed(ep[ep["run"].isin(list(snaps))])
    return (best[0], snaps[best[0]]) if best else (None, None)


def _snapshot_at(snap: dict, t: float, tol: float = 0.02) -> int | None:
    """Index of the snapshot taken within ``tol`` of time t, if any."""
    k = int(abs(snap["t"] - t).argmin())
    return k if abs(snap["t"][k] - t) <= tol else None


def draw_vorticity(data: RunData, select: Selector, out: Output, stem: str) -> list[Path]:
    """Vorticity contours at the snapshot times: best RL filled, no control black dotted; the
    plate in white (no control) and dark grey (RL). Column titles name the RL run."""
    columns = []
    for label in DETERMINISTIC:
        rl_run, rl = _best_vorticity_run(data, select, label)
        base = select(data.episodes, "baselines", [label])
        none_runs = [r for r in base.loc[base["agent"] == "none", "run"].unique()]
        none = next((v for r in none_runs if (v := load_vorticity(r, label)) is not None), None)
        if rl is not None or none is not None:
            ep = data.episodes
            cell = rl_cell_label(ep[ep["run"] == rl_run]) if rl is not None else ""
            columns.append((label, rl, none, cell))
    if not columns:
        return []
    n_snap = max(
        len(next(v for v in (rl, none) if v is not None)["t"]) for _, rl, none, _ in columns
    )
    white = [patheffects.withStroke(linewidth=2.6, foreground=BLACK)]
    filled = None
    with plt.rc_context(PAPER_RC):
        fig, axes = plt.subplots(
            n_snap,
            len(columns),
            figsize=(TEXT_WIDTH * len(columns) / 2, 0.2 + 1.15 * n_snap),
            squeeze=False,
            sharex=True,
            sharey=True,
            layout="constrained",
        )
        for j, (label, rl, none, cell) in enumerate(columns):
            # Rows follow the longer record: an RL episode that ended on a constraint
            # still leaves the no-control snapshots of the later rows.
            ref = max((v for v in (rl, none) if v is not None), key=lambda v: len(v["t"]))
            for i, t in enumerate(ref["t"]):
                ax = axes[i, j]
                if rl is not None and (k := _snapshot_at(rl, t)) is not None:
                    plots.vorticity(rl, k, ax, filled=True, plate_color=DARK_GREY)
                    filled = ax.collections[-1] if ax.collections else filled
                if none is not None and (k := _snapshot_at(none, t)) is not None:
                    plots.vorticity(none, k, ax, filled=False, plate_color="white")
                    ax.lines[-1].set_path_effects(white)
                box = {"facecolor": "white", "edgecolor": "none", "pad": 1.0}
                ax.text(0.01, 0.95, f"$t = {t:.2f}$", transform=ax.transAxes, va="top", bbox=box)
            title = f"{_letter(j)} {disturbance_label(label)} episode"
            title += f"\n{cell} (filled)" if cell else ""
            title += "\nno control (dotted)" if none is not None else ""
            axes[0, j].set_title(title)
            axes[-1, j].set_xlabel(LABELS["x"])
        for ax in axes[:, 0]:
            ax.set_ylabel(LABELS["y"])
        if filled is not None:
            bar = fig.colorbar(filled, ax=axes, location="right", shrink=0.5, aspect=30)
            bar.set_label(r"$\omega$ [$U/c$]")
            bar.set_ticks(plots.VORTICITY_LEVELS)
        return save(fig, out, stem)
