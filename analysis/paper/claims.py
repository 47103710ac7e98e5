"""The paper's claims against the runs: the status box at the top of the README.

``python -m analysis claims --runs results/runs [--write README.md] [--figures DIR]``

Each claim names the runs it needs by their cell keys; its row gives the paper's numbers,
ours at every training budget the runs reached (mean ± s.d. over seeds for the viscous
Table's single episodes, medians of the final episodes for Wagner; an extended run counts
at each budget whose final evaluations it kept, ``final@<N>/``), the seeds, and a verdict
by the one rule of ``docs/results.md`` ("How a claim is judged"): ``holds`` or ``does not
hold`` where a one-sided rank test at 5 % shows the order (the bootstrap CI of the
difference printed beside it), ``not shown`` with p or with the smallest p these seeds
allow, ``not measured`` with what is missing (unfinished runs are named, never used).
``--write`` replaces the text between :data:`BEGIN` and :data:`END` in the given file, so
the box cannot drift from the runs; ``tests/analysis/paper/test_claims.py`` fails when the
README's box differs from what the published runs give.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass
from math import comb
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd
from scipy import stats

from ..core.counts import steps_text
from ..core.load import Run, engine_of, load_episodes, usable_runs
from ..core.metrics import bootstrap_diff_ci, compare_episodes
from .paper import CLAIMS as PAPER

BEGIN = "<!-- claims:begin (python -m analysis claims --runs results/runs --write README.md) -->"
END = "<!-- claims:end -->"


@dataclass(frozen=True)
class Row:
    claim: str
    paper: str
    ours: str
    budget: str
    verdict: str


def _match(run: Run, **keys: object) -> bool:
    return all(run.cell.get(k) == v for k, v in keys.items())


@dataclass
class Runs:
    """The finished and unfinished runs of a folder, with their final episodes at every
    budget they reached: a finished run's ``final/`` and the ``final@<N>/`` an extension
    kept, and an unfinished run's ``final@<N>/`` (budgets it finished before it was
    extended; docs/run-folder.md)."""

    done: list[Run]
    open: list[Run]
    episodes: pd.DataFrame

    @classmethod
    def load(cls, folder: str | Path) -> Runs:
        runs, _ = usable_runs(folder)  # a damaged finished run is no evidence
        done = [r for r in runs if r.complete]
        open_ = [r for r in runs if not r.complete]
        kept = load_episodes(open_, budgets=True)
        kept = kept[kept["final"] != "final"]  # an unfinished run's final/ is no budget's
        episodes = load_episodes(done, budgets=True)
        if len(kept):  # (an empty frame's object columns would turn the returns to objects)
            episodes = pd.concat([episodes, kept], ignore_index=True)
        return cls(done, open_, episodes)

    def select(self, engine: str | None = "sb3", **keys: object) -> tuple[list[Run], list[Run]]:
        def ok(r: Run) -> bool:
            return _match(r, **keys) and (engine is None or engine_of(r) == engine)

        return [r for r in self.done if ok(r)], [r for r in self.open if ok(r)]

    def frame(self, runs: list[Run], label: str) -> pd.DataFrame:
        wanted = {str(r.path) for r in runs}
        ep = self.episodes
        return ep[(ep["run"].isin(wanted)) & (ep["label"] == label)]


def target(run: Run) -> int:
    """The budget a run is trained to: ``status.json``'s ``total_steps`` (the config's when
    the status has none)."""
    total = run.status.get("total_steps", run.cell.get("total_steps"))
    return int(total or 0)


def _not_finished(open_runs: Sequence[Run]) -> str:
    """``not finished: pressure seed 0 at 15089/100000 steps (last recorded state:
    running)``: a published copy of a running run is a snapshot, never a run in progress."""
    if not open_runs:
        return ""
    parts = [
        f"{r.cell.get('obs')} seed {r.cell.get('seed')} at {r.status.get('steps', '?')}/"
        f"{target(r) or '?'} steps (last recorded state: {r.status.get('state') or 'unknown'})"
        for r in sorted(open_runs, key=lambda r: (str(r.cell.get("obs")), r.cell.get("seed") or 0))
    ]
    return "not finished: " + ", ".join(parts)


_pending = _not_finished  # the Wagner and population claims' name for it


# ---------------------------------------------------------------------------------------
# the verdict rule (docs/results.md, "How a claim is judged"): the rank test decides
# "higher", the bootstrap CI of the mean difference is printed beside it

#: the level at which a one-sided rank test shows an order
ALPHA = 0.05


def min_p_mannwhitney(n: int, m: int) -> float:
    """The smallest one-sided exact Mann–Whitney p-value of samples of sizes n and m (every
    value of one above every value of the other): 1 / C(n + m, n)."""
    return 1.0 / comb(n + m, n)


def min_p_wilcoxon(n: int) -> float:
    """The smallest one-sided exact Wilcoxon signed-rank p-value of n differences (all of
    one sign): 1 / 2^n."""
    return 0.5**n


@dataclass(frozen=True)
class Order:
    """Whether sample ``a`` is higher than ``b`` (two sets of seeds: one-sided
    Mann–Whitney) or than a single value ``b`` (one deterministic baseline: one-sided
    Wilcoxon signed-rank of the differences), with the bootstrap CI of the mean
    difference a − b beside it."""

    higher: float  # p of "a higher"
    lower: float  # p of "a lower"
    floor: float  # the smallest p these sample sizes allow
    test: str
    diff: float
    ci: tuple[float, float]

    @property
    def verdict(self) -> str:
        """``higher`` / ``lower`` (the rank test at :data:`ALPHA`), else ``not shown``."""
        if self.higher < ALPHA:
            return "higher"
        if self.lower < ALPHA:
            return "lower"
        return "not shown"

    def p_text(self) -> str:
        p = self.higher if self.verdict != "lower" else self.lower
        return f"{self.test} p = {p:.2g}"

    def small_n(self, n_text: str) -> str:
        """The small-n note where no outcome of these sizes could reach :data:`ALPHA`."""
        if self.floor < ALPHA:
            return ""
        return f"{n_text}: the rank test cannot go below p = {self.floor:.2g}"

    def ci_text(self) -> str:
        lo, hi = self.ci
        return f"Δ {self.diff:+.1f} [{lo:.1f}, {hi:.1f}]"


def order(a: np.ndarray, b: np.ndarray | float) -> Order:
    """:class:`Order` of ``a`` against the seeds ``b`` or the single value ``b``."""
    a = np.asarray(a, float)
    if np.ndim(b) == 0:
        d = a - float(b)
        if np.all(d == 0.0):
            higher = lower = 1.0
        else:
            higher = float(stats.wilcoxon(d, alternative="greater").pvalue)
            lower = float(stats.wilcoxon(d, alternative="less").pvalue)
        lo, hi = bootstrap_diff_ci(np.array([float(b)]), a)
        return Order(higher, lower, min_p_wilcoxon(len(a)), "Wilcoxon", float(d.mean()), (lo, hi))
    b = np.asarray(b, float)
    higher = float(stats.mannwhitneyu(a, b, alternative="greater").pvalue)
    lower = float(stats.mannwhitneyu(a, b, alternative="less").pvalue)
    lo, hi = bootstrap_diff_ci(b, a)
    floor = min_p_mannwhitney(len(a), len(b))
    return Order(higher, lower, floor, "Mann–Whitney", float(a.mean() - b.mean()), (lo, hi))


# ---------------------------------------------------------------------------------------
# viscous: the Table's representative and extreme episodes, RL trained on two pulses

_VISCOUS_RL: dict[str, Any] = {
    "env": "viscous",
    "agent": "td3",
    "disturbance": "two_pulses",
    "memory": 4,
    "fidelity": "paper",  # a run with the authors' code settings is another agent
}
_OBS_NAMES = {"pressure": "pressure", "no_wake": "no pressure"}


def _viscous_rl(runs: Runs, obs: str, label: str) -> dict[int, pd.Series]:
    """Per training budget: the label's return of each two-pulse RL policy that reached it
    (a run folder at one budget: two sweeps of one seed are two policies, and an extended
    run is one policy per budget it reached)."""
    done, open_ = runs.select(**_VISCOUS_RL, obs=obs)
    frame = runs.frame(done + open_, label)
    return {
        int(total): g.groupby("run")["return"].mean() for total, g in frame.groupby("total_steps")
    }


def _viscous_open(runs: Runs) -> dict[int, list[Run]]:
    """Per budget: the unfinished two-pulse RL runs training to it."""
    out: dict[int, list[Run]] = {}
    for obs in _OBS_NAMES:
        for r in runs.select(**_VISCOUS_RL, obs=obs)[1]:
            out.setdefault(target(r), []).append(r)
    return out


def _best_p(runs: Runs, label: str) -> tuple[float, float] | None:
    done, _ = runs.select(env="viscous")
    ps = [r for r in done if str(r.cell.get("agent", "")).startswith("proportional")]
    frame = runs.frame(ps, label)
    if frame.empty:
        return None
    by_gain = frame.groupby("gain")["return"].mean()
    return float(by_gain.max()), float(by_gain.idxmax())


def _n(n: int, word: str) -> str:
    return f"{n} {word}" if n == 1 else f"{n} {word}s"


def _ms(x: pd.Series) -> str:
    """'mean ± std' over policies, std with ddof = 0 as the viscous Table's
    (:mod:`analysis.core.metrics`), so the box and the Table print the same ±."""
    return f"{x.mean():.1f} ± {x.std(ddof=0):.1f}" if len(x) > 1 else f"{x.iloc[0]:.1f}"


def _budget_text(total: int, seeds: Sequence[int], open_runs: Sequence[Run]) -> str:
    counts = " + ".join(map(str, seeds))
    text = f"{steps_text(total)} steps, {counts} {'seed' if list(seeds) == [1] else 'seeds'}"
    return text + (f"; {_not_finished(open_runs)}" if open_runs else "")


def _rows_per_budget(
    runs: Runs,
    claim: str,
    paper: str,
    series: dict[str, dict[int, pd.Series]],
    judge: Callable[[int, dict[str, pd.Series]], tuple[str, str] | None],
    missing: str,
) -> list[Row]:
    """One row per budget reached (the RL policies' values ``series[obs][budget]``, judged
    by ``judge(budget, values) -> (ours, verdict)`` or None when it cannot be) and one per
    budget only unfinished runs train to, ``not measured``."""
    pending = _viscous_open(runs)
    reached = sorted({t for per in series.values() for t in per})
    rows = []
    for total in sorted(set(reached) | set(pending)):
        values = {obs: per[total] for obs, per in series.items() if total in per}
        judged = judge(total, values) if values else None
        mine = pending.get(total, [])
        if judged is None:
            why = _not_finished(mine) or missing
            rows.append(
                Row(claim, paper, "—", f"{steps_text(total)} steps", f"not measured: {why}")
            )
            continue
        ours, verdict = judged
        seeds = [len(v) for v in values.values()]
        rows.append(Row(claim, paper, ours, _budget_text(total, seeds, mine), verdict))
    if not rows:
        rows.append(Row(claim, paper, "—", "—", f"not measured: {missing}"))
    return rows


def _judged(o: Order | None, n_text: str) -> tuple[str, str]:
    """(``holds`` | ``does not hold`` | ``not shown``, the reason in brackets) of one order
    under the rule: the rank test's p, or the small-n note where it cannot go low."""
    if o is None:
        return "not shown", "(1 seed: no rank test)"
    if o.verdict == "higher":
        return "holds", f"({o.p_text()})"
    if o.verdict == "lower":
        return "does not hold", f"(the other way: {o.p_text()})"
    note = o.small_n(n_text)
    return "not shown", f"({note or o.p_text()})"


PRESSURE = "viscous, representative episode: RL with pressure higher than RL without"
REPRESENTATIVE = "viscous, representative episode: RL > best P-control"
EXTREME = "viscous, extreme episode: RL > P-control"


def claim_pressure(runs: Runs) -> list[Row]:
    claim = PRESSURE
    paper = PAPER["pressure"]
    series = {obs: _viscous_rl(runs, obs, "representative") for obs in _OBS_NAMES}

    def judge(total: int, v: dict[str, pd.Series]) -> tuple[str, str] | None:
        if len(v) < 2:
            return None
        a, b = v["pressure"], v["no_wake"]
        o = order(a.to_numpy(), b.to_numpy()) if min(len(a), len(b)) >= 2 else None
        ours = f"{_ms(a)} vs {_ms(b)}" + (f"; {o.ci_text()}" if o else "")
        verdict, why = _judged(o, f"{len(a)} + {len(b)} seeds")
        return ours, f"{verdict} {why}"

    return _rows_per_budget(
        runs, claim, paper, series, judge, "no finished two-pulse RL run of both agents"
    )


def _claim_rl_vs_p(runs: Runs, label: str, claim: str, paper: str) -> list[Row]:
    """Each agent's policies against the best P-control's one deterministic episode: one
    verdict per agent, ``holds`` when it holds for every agent present."""
    best = _best_p(runs, label)
    series = {obs: _viscous_rl(runs, obs, label) for obs in _OBS_NAMES}

    def judge(total: int, v: dict[str, pd.Series]) -> tuple[str, str] | None:
        if best is None:
            return None
        parts, verdicts = [], []
        for obs, x in v.items():
            name = _OBS_NAMES[obs]
            o = order(x.to_numpy(), best[0]) if len(x) >= 2 else None
            parts.append(f"{name} {_ms(x)}" + (f" ({o.ci_text()})" if o else ""))
            verdicts.append((name, *_judged(o, _n(len(x), "seed"))))
        ours = ", ".join(parts) + f" vs best P {best[0]:.1f} (K_p = {best[1]:g})"
        if all(v == "holds" for _, v, _ in verdicts):
            both = "for both " if len(verdicts) > 1 else f"for {verdicts[0][0]} "
            why = ", ".join(f"{name} {w[1:-1]}" for name, _, w in verdicts)
            return ours, f"holds {both}({why})"
        return ours, "; ".join(f"{v} for {name} {w}" for name, v, w in verdicts)

    missing = f"no finished P-control run on the {label} episode" if best is None else "no runs"
    return _rows_per_budget(runs, claim, paper, series, judge, missing)


def claim_representative(runs: Runs) -> list[Row]:
    return _claim_rl_vs_p(
        runs,
        "representative",
        REPRESENTATIVE,
        PAPER["representative"],
    )


def claim_extreme(runs: Runs) -> list[Row]:
    return _claim_rl_vs_p(
        runs,
        "extreme",
        EXTREME,
        PAPER["extreme"],
    )


# ---------------------------------------------------------------------------------------
# Wagner: smooth- and impulsive-trained RL against LQG; the population engine against SB3


def _wagner_vs_lqg(
    runs: Runs,
    disturbance: str,
    label: str,
    claim: str,
    paper: str,
    verdict: Callable[[float, pd.Series, float], str],
) -> list[Row]:
    """RL of the Wagner boxplot cell trained on ``disturbance`` against LQG on the same
    ``label`` episodes, per training budget: ``verdict(pooled median, per-policy medians,
    LQG's median)``."""
    done, open_ = runs.select(
        env="wagner", agent="td3", disturbance=disturbance, obs="full_wake", memory=2
    )
    lqg, _ = runs.select(env="wagner", agent="lqg")
    lq = runs.frame(lqg, label)
    rows = []
    rl = runs.frame(done, label)
    for total, g in rl.groupby("total_steps"):
        same = lq[lq["episode_seed"].isin(set(g["episode_seed"]))]  # LQG on RL's episodes
        if same.empty:
            break
        level = float(same["return"].median())
        # one median per policy (run folder): two sweeps of one seed (a gallery and a study
        # of the same cell) are two policies, counted as such
        seeds = g.groupby("run")["return"].median()
        distinct = g["seed"].nunique()
        word = "seed" if distinct == len(seeds) else "policie"
        shared = same["episode_seed"].nunique()
        pooled = float(g["return"].median())
        ours = (
            f"{pooled:.1f} vs {level:.1f} on the same {shared} episodes "
            f"({(seeds > level).sum()} of {len(seeds)} {word}s above)"
        )
        per_seed = len(g) // len(seeds)
        count = _n(len(seeds), word) + ("" if word == "seed" else f" of {_n(distinct, 'seed')}")
        rows.append(
            Row(
                claim,
                paper,
                ours,
                f"{steps_text(int(total))} steps, {count} × {per_seed} episodes",
                verdict(pooled, seeds, level),
            )
        )
    if not rows:
        why = "no finished LQG run" if lq.empty else (_pending(open_) or "no finished run")
        rows.append(Row(claim, paper, "—", "—", f"not measured: {why}"))
    return rows


def _exceeds(pooled: float, seeds: pd.Series, level: float) -> str:
    """Exceeds: the policies' medians above LQG's by the one-sided Wilcoxon test (the
    rule of docs/results.md, "How a claim is judged")."""
    if len(seeds) < 2:
        return "not shown (1 seed: no rank test)"
    verdict, why = _judged(order(seeds.to_numpy(), level), _n(len(seeds), "policy"))
    return f"{verdict} {why}".replace("policys", "policies")


def claim_wagner_smooth(runs: Runs) -> list[Row]:
    return _wagner_vs_lqg(
        runs,
        "smooth",
        "smooth",
        "Wagner, smooth episodes: RL trained on smooth above LQG (the policies' medians)",
        PAPER["wagner_smooth"],
        _exceeds,
    )


#: The fewest policies with which a one-sided Wilcoxon test can reach p < 0.05 (all below:
#: p = 1/2^n, 0.031 for n = 5).
MIN_RANK_TEST = 5


def _matches(pooled: float, seeds: pd.Series, level: float) -> str:
    """Matches: the policies' medians are not below LQG's by a one-sided Wilcoxon
    signed-rank test at the 5 % level (above it, or level with it, holds)."""
    if pooled >= level:
        return "holds"
    if len(seeds) < MIN_RANK_TEST:
        return (
            f"not measured: below LQG with {len(seeds)} "
            f"{'policy' if len(seeds) == 1 else 'policies'}, too few for the rank test to "
            f"reject (it needs {MIN_RANK_TEST})"
        )
    p = float(stats.wilcoxon(seeds.to_numpy() - level, alternative="less").pvalue)
    if p < 0.05:
        return f"does not hold (below LQG: Wilcoxon p = {p:.2g})"
    return f"holds (not detectably below LQG: Wilcoxon p = {p:.2f})"


def claim_wagner_impulsive(runs: Runs) -> list[Row]:
    return _wagner_vs_lqg(
        runs,
        "impulsive",
        "impulsive",
        "Wagner, impulsive episodes: RL trained on impulsive matches LQG (median; "
        "one-sided rank test of the policies' medians)",
        PAPER["wagner_impulsive"],
        _matches,
    )


def _wagner_cells(runs: Runs) -> dict[tuple[str, str], pd.DataFrame]:
    """(trained on, evaluated on) → the final episodes of the SB3 Wagner boxplot cell (full
    wake, memory 2) at its largest training budget; only the cells with finished runs."""
    out = {}
    for trained in ("smooth", "impulsive", "mixed"):
        done, _ = runs.select(
            env="wagner", agent="td3", disturbance=trained, obs="full_wake", memory=2
        )
        for label in ("smooth", "impulsive"):
            frame = runs.frame(done, label)
            if not frame.empty:
                out[trained, label] = frame[frame["total_steps"] == frame["total_steps"].max()]
    return out


def _lacking(cells: dict[tuple[str, str], pd.DataFrame], need: Sequence[tuple[str, str]]) -> str:
    """The "not measured" verdict naming the training disturbances whose cells are missing,
    or "" when every needed (trained on, evaluated on) cell is there."""
    missing = sorted({f"trained on {trained}" for trained, label in need
                      if (trained, label) not in cells})  # fmt: skip
    return "not measured: no finished run " + ", ".join(missing) if missing else ""


def _budget(frames: dict[str, pd.DataFrame]) -> str:
    """``5·10^4 steps, 10 + 10 seeds (trained on smooth + impulsive) × 100 episodes``."""
    totals = sorted({int(t) for f in frames.values() for t in f["total_steps"]})
    seeds = " + ".join(str(f["run"].nunique()) for f in frames.values())
    per = sorted({len(f) // max(f["run"].nunique(), 1) for f in frames.values()})
    return (
        f"{'/'.join(steps_text(t) for t in totals)} steps, {seeds} seeds (trained on "
        f"{' + '.join(frames)}) × {'/'.join(map(str, per))} episodes"
    )


def _worst_no_control(runs: Runs, label: str, frame: pd.DataFrame) -> float | None:
    none, _ = runs.select(env="wagner", agent="none")
    nc = runs.frame(none, label)
    nc = nc[nc["episode_seed"].isin(set(frame["episode_seed"]))]
    return None if nc.empty else float(nc["return"].min())


def claim_wagner_transfer(runs: Runs) -> list[Row]:
    """Does not transfer automatically: on some type, the policies trained on the other type
    are below those trained on it, or one of them goes unstable (an episode worse than no
    control's worst on the same episodes)."""
    claim = "Wagner: a policy does not automatically transfer to the other disturbance type"
    paper = PAPER["wagner_transfer"]
    cells = _wagner_cells(runs)
    pairs = (("smooth", "impulsive"), ("impulsive", "smooth"))  # (trained on, evaluated on)
    if lacking := _lacking(cells, [c for a, b in pairs for c in ((a, b), (b, b))]):
        return [Row(claim, paper, "—", "—", lacking)]
    parts, fails = [], []
    for trained, label in pairs:
        cross, own = cells[trained, label], cells[label, label]
        worst = _worst_no_control(runs, label, cross)
        unstable = 0 if worst is None else int((cross.groupby("run")["return"].min() < worst).sum())
        below = _policies_lower(cross, own)
        parts.append(
            f"{trained}-trained on {label} {cross['return'].median():.1f} vs "
            f"{own['return'].median():.1f} ({label}-trained), "
            f"{unstable} of {cross['run'].nunique()} unstable"
        )
        fails.append(below or unstable > 0)
    verdict = "holds" if any(fails) else "does not hold (each transfers as well as trained)"
    frames = {"smooth": cells[pairs[0]], "impulsive": cells[pairs[1]]}
    return [Row(claim, paper, "; ".join(parts), _budget(frames), verdict)]


def claim_wagner_mixed(runs: Runs) -> list[Row]:
    """Mixed-trained: a lower median than the cell trained on each type, and a worst episode
    above the cross-type cell's worst, on both types."""
    claim = (
        "Wagner: mixed-trained policies slightly lower on each type than those trained on it, "
        "worst episode better than the cross-type ones"
    )
    paper = PAPER["wagner_mixed"]
    cells = _wagner_cells(runs)
    need = [(m, t) for t in ("smooth", "impulsive") for m in ("mixed", t, _other(t))]
    if lacking := _lacking(cells, need):
        return [Row(claim, paper, "—", "—", lacking)]
    parts, failed = [], []
    for label in ("smooth", "impulsive"):
        mixed, own, cross = cells["mixed", label], cells[label, label], cells[_other(label), label]
        m, o = mixed["return"].median(), own["return"].median()
        wm, wc = mixed["return"].min(), cross["return"].min()
        parts.append(f"{label}: {m:.1f} vs {o:.1f}, worst {wm:.1f} vs {wc:.1f}")
        if not _policies_lower(mixed, own):
            failed.append(f"not lower on {label} by the rank test")
        if wm <= wc:
            failed.append(f"worst not better on {label}")
    verdict = "holds" if not failed else f"does not hold ({', '.join(failed)})"
    ours = "mixed vs trained on the type, worst vs the cross-type: " + "; ".join(parts)
    frames = {d: cells[d, "smooth"] for d in ("mixed", "smooth", "impulsive")}
    return [Row(claim, paper, ours, _budget(frames), verdict)]


def _policies_lower(a: pd.DataFrame, b: pd.DataFrame) -> bool:
    """``a``'s policies (run folders) lower than ``b``'s by the one-sided Mann–Whitney test
    of their median returns (docs/results.md, "How a claim is judged")."""
    ma, mb = a.groupby("run")["return"].median(), b.groupby("run")["return"].median()
    return min(len(ma), len(mb)) >= 2 and order(ma.to_numpy(), mb.to_numpy()).verdict == "lower"


def _other(label: str) -> str:
    return {"smooth": "impulsive", "impulsive": "smooth"}[label]


def claim_population(runs: Runs) -> list[Row]:
    """The population engine against SB3 on the smooth-trained Wagner cell: one row for
    the episodes it was trained on (smooth) and one for those it was not (impulsive)."""
    paper = PAPER["population"]
    keys = {
        "env": "wagner",
        "agent": "td3",
        "disturbance": "smooth",
        "obs": "full_wake",
        "memory": 2,
    }
    sb3, open_s = runs.select("sb3", **keys)
    pop, open_p = runs.select("population", **keys)
    rows = []
    for label, what in (("smooth", "smooth episodes"), ("impulsive", "impulsive episodes")):
        claim = f"population engine (fp32) = SB3 engine, smooth-trained Wagner cell, {what}"
        a, b = runs.frame(sb3, label), runs.frame(pop, label)
        if a["seed"].nunique() < 2 or b["seed"].nunique() < 2:
            why = _pending(open_s + open_p) or "fewer than 2 finished seeds per engine"
            rows.append(Row(claim, paper, "—", "—", f"not measured: {why}"))
            continue
        c = compare_episodes(a, b, label)
        lo, hi = c.ci
        ours = (
            f"median {c.a_pooled_median:.1f} (SB3) vs {c.b_pooled_median:.1f} (population); "
            f"Δ mean of seed medians {c.mean_diff:+.2f} [{lo:.2f}, {hi:.2f}], "
            f"Mann–Whitney p = {c.mannwhitney_p:.2f}"
        )
        totals = sorted({int(t) for t in a["total_steps"]})
        seeds = f"{a['seed'].nunique()} + {b['seed'].nunique()} seeds"
        budget = f"{'/'.join(steps_text(t) for t in totals)} steps, {seeds}"
        named = c.verdict.replace("B higher", "population higher")
        named = named.replace("A higher", "SB3 higher")
        if named.startswith("no"):
            verdict = f"holds ({named})"
        else:
            verdict = f"does not hold ({named}: Mann–Whitney p = {c.mannwhitney_p:.2g})"
        rows.append(Row(claim, paper, ours, budget, verdict))
    return rows


CLAIMS: tuple[Callable[[Runs], list[Row]], ...] = (
    claim_pressure,
    claim_representative,
    claim_extreme,
    claim_wagner_smooth,
    claim_wagner_impulsive,
    claim_wagner_transfer,
    claim_wagner_mixed,
    claim_population,
)


def claims_table_of(runs: Runs) -> list[Row]:
    return [row for claim in CLAIMS for row in claim(runs)]


def claims_table(folder: str | Path) -> list[Row]:
    return claims_table_of(Runs.load(folder))


def render(rows: Sequence[Row], folder: str) -> str:
    """The Markdown box (table plus one line saying where it comes from)."""
    lines = [
        "| claim | paper | ours | budget, seeds | verdict |",
        "|---|---|---|---|---|",
        *(f"| {r.claim} | {r.paper} | {r.ours} | {r.budget} | {r.verdict} |" for r in rows),
        "",
        f"Generated from the finished runs in `{folder}` by `python -m analysis claims` "
        "(details and figures: [docs/results.md](docs/results.md)).",
    ]
    return "\n".join(lines)


def replace_box(text: str, box: str) -> str:
    """``text`` with the part between :data:`BEGIN` and :data:`END` replaced by ``box``."""
    try:
        head, rest = text.split(BEGIN, 1)
        _, tail = rest.split(END, 1)
    except ValueError as err:
        raise SystemExit(f"the markers {BEGIN!r} … {END!r} are not both in the file") from err
    return f"{head}{BEGIN}\n{box}\n{END}{tail}"
