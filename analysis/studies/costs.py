"""``python -m analysis costs --runs DIR [--format text|md]``: what the runs cost, from their
own ``status.json``.

One table per host (the CPU model and its AVX2 / AVX-512 / AMX flags that ``status.json``
records, ``docs/run-folder.md``; "not recorded" for folders written before it did), one row
per experiment × scale × set-up × kind (training or baseline runs):

- **per run**: ``wall_time`` of ``status.json`` (training and checkpoint evaluations, over
  every launch) plus the final evaluations (``wall_time`` of each ``final/<label>/meta.json``),
  median (min–max) over the finished runs. Unfinished runs (``running``, ``finals``,
  ``interrupted``, ``failed``) are counted in their own column and never enter it;
- **steps/s**: ``steps`` / ``wall_time`` per run (checkpoint evaluations included), median;
- **CPU-h**: per-run time × the cores the run used (1 for an SB3 run, one run per core;
  ``engine.threads`` / members for a member of a population), summed over the finished runs;
- **whole sweep**: the experiment's number of runs (:data:`SWEEP_RUNS`; the runs found for
  other names), its CPU-hours (mean per-run CPU-hours × runs) and its wall time on two
  cores, max(CPU-hours / 2, the longest run).

For each experiment measured at ``quick`` scale and not at ``paper`` scale on the same host,
a row ``paper (extrapolated)`` follows: per run, the paper budget's ``total_steps`` (from the
run's ``config.yaml``) ÷ the run's measured steps/s, plus its measured final evaluations
(both scales run the same final evaluations). The measured rate includes the quick scale's
checkpoint evaluations, every 5 000 steps against the paper's 10 000, so the extrapolation
errs long where evaluations are expensive (viscous). Baselines train nothing: their paper
row is the measured one.
"""

from __future__ import annotations

import argparse
import json
import statistics
from collections.abc import Iterable, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from ..core.load import Run, RunData, find_runs, launched_experiment, read_config
from ..core.output import Output, Result, Study

#: Runs of each paper experiment's whole sweep (its command in ``analysis.paper.figures``: the
#: product of the experiment's sweeper parameters × seeds; ``tests/analysis/test_costs.py``
#: checks these against ``conf/experiment/``).
SWEEP_RUNS: dict[str, int] = {
    "wagner_curves": 120,
    "wagner_boxplots": 30,
    "wagner_baselines": 3,
    "wagner_responses": 1,
    "viscous_curves": 40,
    "viscous_baselines": 5,
    "viscous_convergence": 20,
}
NOT_RECORDED = "not recorded"
#: the markers of the generated table in a page (``--write``: ``docs/costs.md``)
BEGIN = (
    "<!-- costs:begin (python -m analysis costs --runs results/runs --format md "
    "--write docs/costs.md) -->"
)
END = "<!-- costs:end -->"
EXTRAPOLATED_FROM = "quick"
FORMATS = ("text", "md")


@dataclass(frozen=True)
class RunCost:
    """One run folder's cost facts."""

    path: Path
    experiment: str
    name: str
    env: str
    scale: str
    setup: str
    kind: str  # "training" or "baseline"
    host: str
    state: str
    steps: int
    wall_s: float  # training and checkpoint evaluations (status.json wall_time)
    finals_s: float  # final evaluations (final/*/meta.json wall_time)
    cores: float  # cores the run used (its share of a population's threads)
    paper_steps: int | None  # the paper budget's total_steps (config.yaml)

    @property
    def done(self) -> bool:
        return self.state == "done"

    @property
    def seconds(self) -> float:
        return self.wall_s + self.finals_s

    @property
    def rate(self) -> float | None:
        """Env steps per second of training (checkpoint evaluations included)."""
        return self.steps / self.wall_s if self.steps > 0 and self.wall_s > 0 else None


def _config(path: Path) -> dict[str, Any]:
    return read_config(path)


def _get(doc: Any, dotted: str, default: Any = None) -> Any:
    for part in dotted.split("."):
        if not isinstance(doc, dict) or part not in doc:
            return default
        doc = doc[part]
    return doc


def host_of(status: dict[str, Any]) -> str:
    """The host a run ran on: ``<model>[, family <family>.<model number>] (<isa>: <flags>)``
    (the family where ``status.json`` has it: one model name can cover CPU generations of
    very different speed), ``mixed: …`` when its launches ran on several hosts, ``not
    recorded`` for a folder written before hosts were."""
    hosts = [h for h in status.get("launch_hosts") or [] if isinstance(h, str)]
    if len(hosts) > 1:
        return "mixed: " + "; ".join(hosts)
    cpu = status.get("cpu")
    if not isinstance(cpu, dict) or not cpu.get("model"):
        return NOT_RECORDED
    flags = " ".join(cpu.get("flags") or []) or "none of AVX2/AVX-512/AMX"
    model = cpu["model"] + (f", family {cpu['family']}" if cpu.get("family") else "")
    return f"{model} ({cpu.get('isa', '?')}: {flags}; {cpu.get('cores', '?')} cores)"


def _setup(config: dict[str, Any], status: dict[str, Any]) -> tuple[str, float]:
    """A short description of how the run was carried out, and the cores it used."""
    engine = status.get("engine") if isinstance(status.get("engine"), dict) else None
    if engine and engine.get("name") == "population":
        members = max(int(engine.get("members") or 1), 1)
        threads = max(int(engine.get("threads") or 1), 1)
        text = f"population {engine.get('precision', '?')} {engine.get('device', '?')}"
        text += f", P={members}"
        cores = threads / members
    else:
        text, cores = "sb3", float(max(int(config.get("torch_threads") or 1), 1))
    backend = _get(config, "env.kwargs.backend")
    if backend and backend != "numpy":
        text += f", evaluations {backend} {_get(config, 'env.kwargs.dtype', '')}".rstrip()
    return text, cores


def _scale(run: Run, config: dict[str, Any]) -> str:
    scale = str(run.cell.get("scale") or _get(config, "scale.name") or "?")
    budget = _get(config, f"env.budget.{scale}.total_steps")
    total = run.cell.get("total_steps")
    if budget is not None and total is not None and int(total) not in (0, int(budget)):
        return f"{scale}, total_steps={int(total)}"
    return scale


def _finals_seconds(path: Path) -> float:
    total = 0.0
    for meta in sorted((path / "final").glob("*/meta.json")):
        try:
            total += float(json.loads(meta.read_text()).get("wall_time") or 0.0)
        except (OSError, ValueError, AttributeError):
            continue
    return total


def run_cost(run: Run) -> RunCost:
    """The cost facts of one run folder (:class:`RunCost`)."""
    config = _config(run.path)
    st = run.status
    setup, cores = _setup(config, st)
    steps = int(st.get("steps") or 0)
    total = int(run.cell.get("total_steps") or st.get("total_steps") or 0)
    paper = _get(config, "env.budget.paper.total_steps")
    return RunCost(
        path=run.path,
        experiment=launched_experiment(run.path) or str(run.cell.get("name")),
        name=str(run.cell.get("name")),
        env=str(run.cell.get("env")),
        scale=_scale(run, config),
        setup=setup,
        kind="training" if total > 0 or steps > 0 else "baseline",
        host=host_of(st),
        state=str(st.get("state") or "unknown"),
        steps=steps,
        wall_s=float(st.get("wall_time") or 0.0),
        finals_s=_finals_seconds(run.path),
        cores=cores,
        paper_steps=int(paper) if paper is not None else None,
    )


@dataclass
class Row:
    """One row of a host's table."""

    experiment: str
    scale: str
    setup: str
    kind: str
    done: list[float] = field(default_factory=list)  # per-run seconds of the finished runs
    rates: list[float] = field(default_factory=list)
    cpu_h: list[float] = field(default_factory=list)  # per finished run
    unfinished: dict[str, int] = field(default_factory=dict)
    sweep_runs: int = 0
    extrapolated: bool = False

    @property
    def sweep_cpu_h(self) -> float | None:
        return statistics.fmean(self.cpu_h) * self.sweep_runs if self.cpu_h else None

    @property
    def two_cores_s(self) -> float | None:
        total = self.sweep_cpu_h
        if total is None:
            return None
        return max(total * 3600 / 2, max(self.done))


def _label(cost: RunCost) -> str:
    return cost.experiment if cost.name == cost.experiment else f"{cost.experiment} ({cost.name})"


def tables(costs: Iterable[RunCost]) -> dict[str, list[Row]]:
    """host → its rows (measured, then the extrapolated paper rows), sorted."""
    groups: dict[tuple[str, str, str, str, str], list[RunCost]] = {}
    for c in costs:
        groups.setdefault((c.host, _label(c), c.scale, c.setup, c.kind), []).append(c)
    out: dict[str, list[Row]] = {}
    for (host, label, scale, setup, kind), runs in sorted(groups.items()):
        row = Row(label, scale, setup, kind)
        for c in runs:
            if c.done:
                row.done.append(c.seconds)
                row.cpu_h.append(c.seconds * c.cores / 3600)
                if c.rate is not None:
                    row.rates.append(c.rate)
            else:
                row.unfinished[c.state] = row.unfinished.get(c.state, 0) + 1
        experiment = runs[0].experiment
        row.sweep_runs = SWEEP_RUNS.get(experiment, len(runs))  # not a paper sweep: as found
        out.setdefault(host, []).append(row)
        paper_measured = any(
            k[0] == host and k[1] == label and k[2].startswith("paper") and k[3:] == (setup, kind)
            for k in groups
        )
        if scale == EXTRAPOLATED_FROM and not paper_measured and row.done:
            out[host].append(_extrapolate(row, [c for c in runs if c.done]))
    return out


def _extrapolate(measured: Row, runs: Sequence[RunCost]) -> Row:
    """The paper-scale row of ``measured`` (module docstring)."""
    row = Row(measured.experiment, "paper (extrapolated)", measured.setup, measured.kind)
    row.sweep_runs, row.extrapolated = measured.sweep_runs, True
    for c in runs:
        if c.kind == "baseline":
            seconds = c.seconds
        elif c.rate is not None and c.paper_steps:
            seconds = c.paper_steps / c.rate + c.finals_s
            row.rates.append(c.rate)
        else:
            continue
        row.done.append(seconds)
        row.cpu_h.append(seconds * c.cores / 3600)
    return row


def duration(seconds: float | None) -> str:
    """``42 s``, ``12 min``, ``3.2 h``, ``4.5 days``."""
    if seconds is None:
        return "—"
    if seconds < 90:
        return f"{seconds:.0f} s"
    if seconds < 5400:
        return f"{seconds / 60:.0f} min"
    if seconds < 2 * 86400:
        return f"{seconds / 3600:.1f} h"
    return f"{seconds / 86400:.1f} days"


def _hours(h: float | None) -> str:
    if h is None:
        return "—"
    return f"{h:.2f}" if h < 10 else f"{h:.0f}"


COLUMNS = (
    "experiment",
    "scale",
    "set-up",
    "kind",
    "runs done",
    "unfinished",
    "per run, median (min–max)",
    "steps/s per run",
    "CPU-h (done runs)",
    "sweep runs",
    "sweep CPU-h",
    "sweep on 2 cores",
)


def cells(row: Row) -> list[str]:
    """The table cells of ``row`` (:data:`COLUMNS`)."""
    per = "—"
    if row.done:
        low, high = duration(min(row.done)), duration(max(row.done))
        per = f"{duration(statistics.median(row.done))} ({low}–{high})" if low != high else low
    unfinished = ", ".join(f"{n} {s}" for s, n in sorted(row.unfinished.items())) or "0"
    rate = f"{statistics.median(row.rates):.1f}" if row.rates else "—"
    measured = "extrapolated" if row.extrapolated else _hours(sum(row.cpu_h) if row.cpu_h else None)
    return [
        row.experiment,
        row.scale,
        row.setup,
        row.kind,
        "extrapolated" if row.extrapolated else str(len(row.done)),
        "—" if row.extrapolated else unfinished,
        per,
        rate,
        measured,
        str(row.sweep_runs),
        _hours(row.sweep_cpu_h),
        duration(row.two_cores_s),
    ]


NOTE = (
    "per run: status.json wall_time (training and checkpoint evaluations, all launches) + "
    "final evaluations (final/*/meta.json wall_time), finished runs only; CPU-h: per-run time "
    "× cores used (1 per SB3 run; threads/members in a population); sweep on 2 cores: "
    "max(sweep CPU-h / 2, longest run); paper (extrapolated): the paper budget's total_steps "
    "÷ each quick run's measured steps/s (quick's checkpoint evaluations included) + its "
    "final evaluations."
)


def render(by_host: dict[str, list[Row]], fmt: str = "text") -> str:
    """The tables as aligned text or Markdown (``fmt``: ``text`` or ``md``)."""
    if fmt not in FORMATS:
        raise ValueError(f"format {fmt!r}: use one of {', '.join(FORMATS)}")
    parts = []
    for host, rows in by_host.items():
        body = [cells(r) for r in rows]
        if fmt == "md":
            lines = [f"**Host: {host}**", ""]
            lines.append("| " + " | ".join(COLUMNS) + " |")
            lines.append("|" + "---|" * len(COLUMNS))
            lines += ["| " + " | ".join(b) + " |" for b in body]
        else:
            widths = [max(len(x) for x in col) for col in zip(COLUMNS, *body, strict=True)]
            lines = [f"host: {host}"]
            lines.append("  ".join(c.ljust(w) for c, w in zip(COLUMNS, widths, strict=True)))
            lines += ["  ".join(c.ljust(w) for c, w in zip(b, widths, strict=True)) for b in body]
        parts.append("\n".join(lines))
    parts.append(NOTE if fmt == "text" else f"*{NOTE}*")
    return "\n\n".join(parts) + "\n"


def make(runs: Path, data: RunData, out: Output, names: Sequence[str] | None) -> list[Result]:
    """The :class:`~analysis.core.output.Study` entry: ``costs.md``, every run folder below
    ``runs`` (not under ``--name``), finished or not, as ``python -m analysis costs``."""
    if names is not None:  # a table of every run folder: drawn for the whole folder only
        return []
    found = find_runs(runs)
    if not found:
        return []
    out.dir.mkdir(parents=True, exist_ok=True)
    (path := out.dir / "costs.md").write_text(render(tables(run_cost(r) for r in found), "md"))
    return [Result("costs", [path])]


STUDY = Study("costs", "python -m sweep.launch experiment=<experiment> -m", make)


def main(argv: Sequence[str] | None = None) -> int:
    parser = argparse.ArgumentParser(
        prog="python -m analysis costs",
        description=__doc__.split("\n\n")[0] if __doc__ else None,
    )
    parser.add_argument("--runs", type=Path, default=Path("runs"), help="run folders (searched)")
    parser.add_argument(
        "--format", choices=FORMATS, default="text", help="aligned text or a Markdown table"
    )
    parser.add_argument(
        "--write",
        type=Path,
        default=None,
        help="rewrite the Markdown table between the costs markers of this page "
        "(docs/costs.md) instead of printing it",
    )
    args = parser.parse_args(argv)
    runs = find_runs(args.runs)
    if not runs:
        print(f"analysis costs: no run folders under {args.runs}")
        return 0
    if args.write is None:
        print(render(tables(run_cost(r) for r in runs), args.format), end="")
        return 0
    text = args.write.read_text()
    if BEGIN not in text or END not in text.split(BEGIN, 1)[-1]:
        raise SystemExit(f"{args.write}: the markers {BEGIN!r} … {END!r} are not both there")
    head, rest = text.split(BEGIN, 1)
    table = render(tables(run_cost(r) for r in runs), "md").strip()
    args.write.write_text(f"{head}{BEGIN}\n{table}\n{END}{rest.split(END, 1)[1]}")
    print(f"{args.write}: costs table rewritten from {args.runs}")
    return 0
