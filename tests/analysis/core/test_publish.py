"""``python -m analysis publish``: the compact copy of the run folders (``results/runs``)
holds exactly the files the figures are drawn from, skips unfinished runs unless asked, is
idempotent, and draws the same figures and tables as the original folders."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from analysis.__main__ import main
from tests.analysis import fixture_runs as fx

#: the compact files every fixture run gets besides what fixture_runs writes
HYDRA = (".hydra/overrides.yaml", ".hydra/config.yaml")
#: what a real run folder also holds, none of which may be published
HEAVY = (
    "model.zip",
    "checkpoints/model_400.zip",
    "checkpoints/resume_400.zip",
    "checkpoints/buffer_400.npz",
    "checkpoints/state_400.pkl",
    "checkpoints/checkpoint_400.json",
    "checkpoints/latest.json",
    "tensorboard/events.out.tfevents.1765000000.host.1.0",
    "launch.log",
    ".hydra/hydra.yaml",
)
VISCOUS = ("viscous", "two_pulses", "no_wake", 4)
#: the launch record's text files, which name the runs folder
RECORDS = ("config.yaml", "command.txt", ".hydra/overrides.yaml", ".hydra/config.yaml")


def _dress(run: Path, experiment: str) -> None:
    """Give a fixture run what a launch also writes: Hydra's record, training episodes,
    final meta.json, and the heavy files (models, checkpoints, buffers, events, log)."""
    (run / ".hydra").mkdir(exist_ok=True)
    (run / ".hydra/overrides.yaml").write_text(f"- experiment={experiment}\n- seed=0\n")
    (run / ".hydra/config.yaml").write_text("seed: 0\n")
    (run / "train_episodes.csv").write_text("step,episode,return,length,wall_time\n200,0,1,200,1\n")
    for label in (run / "final").glob("*"):
        (label / "meta.json").write_text(json.dumps({"eval_disturbance": label.name}))
    for rel in HEAVY:
        (run / rel).parent.mkdir(parents=True, exist_ok=True)
        (run / rel).write_bytes(b"PK\x03\x04" + bytes(64))


def build(root: Path) -> dict[str, Path]:
    """demo (Wagner, smoke), the viscous baselines with vorticity, the impulse response, all
    dressed; a running demo seed; a finished run whose vorticity.npz is too large."""
    fx.build_demo(root)
    rng = np.random.default_rng(1)
    for gain in (0.0, *fx.P_GAINS):
        agent = "none" if gain == 0 else f"proportional-{gain}"
        finals = fx._viscous_finals(gain, None, gain == 0, rng)
        fx.write_run(root, "viscous_baselines", *VISCOUS, agent, 0, finals=finals)
    finals = {"impulse": (fx.episodes([190.0]), fx.wagner_series("impulse", "lqg", 0.0), None)}
    fx.write_run(root, "wagner_responses", "wagner", "none", "no_wake", 1, "lqg", 0, finals=finals)
    for run in root.rglob("seed_*"):
        _dress(run, run.parent.parent.name)
    running = fx.write_run(
        root, "demo", "wagner", "smooth", "no_wake", 2, "td3", 7,
        fx.evaluations("no_wake", 2, 7, ("smooth",)).head(20), eval_disturbances=("smooth",),
    )  # fmt: skip
    _dress(running, "demo")
    (running / "status.json").write_text(json.dumps({"state": "running", "steps": 400}))
    big = fx.write_run(
        root, "big", *VISCOUS, "none", 0,
        finals={"extreme": (fx.episodes([1.0], "viscous"), None, fx.vorticity("extreme", 0))},
    )  # fmt: skip
    _dress(big, "viscous_baselines")
    noise = np.random.default_rng(0).standard_normal(300_000)  # 2.4 MB, incompressible
    np.savez(big / "final/extreme/vorticity.npz", omega=noise)
    return {"running": running, "big": big}


def files(root: Path) -> set[str]:
    return {str(p.relative_to(root)) for p in root.rglob("*") if p.is_file()}


def expected(root: Path, runs) -> set[str]:
    """What must be published: written out here from the contract, not from the module."""
    out = set()
    for run in runs:
        rel = run.relative_to(root)
        for name in ("config.yaml", "command.txt", "status.json", "evaluations.csv"):
            if (run / name).exists():
                out.add(f"{rel}/{name}")
        out |= {f"{rel}/{name}" for name in (*HYDRA, "train_episodes.csv")}
        for label in (run / "final").glob("*"):
            for name in ("episodes.csv", "series.csv", "meta.json", "vorticity.npz"):
                path = label / name
                if path.exists() and not (name.endswith(".npz") and path.stat().st_size > 2e6):
                    out.add(f"{rel}/final/{label.name}/{name}")
    return out


@pytest.fixture
def tree(tmp_path):
    root = tmp_path / "runs"
    extra = build(root)
    return root, extra


def publish(src: Path, dest: Path, capsys, *flags: str) -> list[str]:
    assert main(["publish", "--runs", str(src), "--to", str(dest), *flags]) == 0
    return capsys.readouterr().out.splitlines()


def test_publishes_exactly_the_compact_files(tree, tmp_path, capsys):
    root, extra = tree
    dest = tmp_path / "published"
    lines = publish(root, dest, capsys)
    done = [p for p in root.rglob("seed_*") if p != extra["running"]]
    assert files(dest) == expected(root, done)
    got = files(dest)
    assert not any(f.endswith(".zip") or "checkpoints" in f or "tensorboard" in f for f in got)
    assert not any(f.endswith(("launch.log", "hydra.yaml", ".pkl")) for f in got)
    big = str(extra["big"].relative_to(root))
    assert f"{big}/final/extreme/episodes.csv" in got
    assert f"{big}/final/extreme/vorticity.npz" not in got  # 2.4 MB: left out, said so
    assert any(ln.startswith("  left out final/extreme/vorticity.npz (2.4 MB") for ln in lines)
    small = "viscous_baselines/viscous__two_pulses__no_wake__m4__none/seed_0"
    assert f"{small}/final/representative/vorticity.npz" in got
    copied = [ln for ln in lines if ln.startswith("copied ")]
    assert len(copied) == len(done)
    assert lines[-1].startswith(f"published {len(done)} of {len(done) + 1} run folders")
    size = sum((dest / f).stat().st_size for f in got) / 1e6
    assert lines[-1].endswith(f"total {size:.2f} MB")


def test_unfinished_run_skipped_unless_asked(tree, tmp_path, capsys):
    root, extra = tree
    rel = str(extra["running"].relative_to(root))
    dest = tmp_path / "published"
    lines = publish(root, dest, capsys)
    assert f"skipped {rel}: state running (--include-incomplete copies it)" in lines
    assert not (dest / rel).exists()
    assert "(1 unfinished skipped)" in lines[-1]
    lines = publish(root, dest, capsys, "--include-incomplete")
    (line,) = [ln for ln in lines if ln.startswith(f"copied {rel}:")]
    assert "state running: incomplete, copied on request" in line
    assert files(dest / rel) == {f[len(rel) + 1 :] for f in expected(root, [extra["running"]])}


def test_republishing_is_idempotent_and_follows_changes(tree, tmp_path, capsys):
    root, _ = tree
    dest = tmp_path / "published"
    publish(root, dest, capsys)
    before = {f: (dest / f).stat().st_mtime_ns for f in files(dest)}
    content = {f: (dest / f).read_bytes() for f in before}
    lines = publish(root, dest, capsys)
    assert ": 0 files written," in lines[-1]
    assert all(" 0 written, " in ln for ln in lines if ln.startswith("copied "))
    assert {f: (dest / f).stat().st_mtime_ns for f in files(dest)} == before
    assert {f: (dest / f).read_bytes() for f in before} == content
    assert not list(dest.rglob(".*.tmp-*"))
    # a source that changed: one file rewritten, a vanished final label removed
    run = fx.run_dir(root, "demo", "wagner", "smooth", "pressure", 2, "td3", 0)
    with open(run / "evaluations.csv", "a") as fh:
        fh.write("50000,smooth,1000000,1.0,200,0.1,1.0,0.01,,False,99.0\n")
    for f in (run / "final/impulsive").iterdir():
        f.unlink()
    (run / "final/impulsive").rmdir()
    rel = run.relative_to(root)
    lines = publish(root, dest, capsys)
    (line,) = [ln for ln in lines if ln.startswith(f"copied {rel}:")]
    assert " 1 written, " in line and "3 removed" in line
    assert (dest / rel / "evaluations.csv").read_bytes() == (run / "evaluations.csv").read_bytes()
    assert not (dest / rel / "final/impulsive").exists()
    assert ": 1 files written," in lines[-1]


def test_refuses_a_destination_inside_the_runs(tree, capsys):
    root, _ = tree
    assert main(["publish", "--runs", str(root), "--to", str(root / "pub")]) == 2
    assert "inside --runs" in capsys.readouterr().err


def test_figures_and_tables_are_the_same_from_the_published_copy(
    tree, tmp_path, capsys, monkeypatch
):
    """Every figure is built (data selected, plotted) from each copy; rendering to PNG is
    replaced by writing the figure's title texts, which does not depend on the copy and
    would take most of this test's time. Tables are written as they are."""
    from matplotlib.figure import Figure

    def titles(fig, path, **_):
        texts = [ax.get_title() for ax in fig.axes] + [t.get_text() for t in fig.texts]
        Path(path).write_text("\n".join(texts))

    monkeypatch.setattr(Figure, "savefig", titles)
    root, _ = tree
    dest = tmp_path / "published"
    publish(root, dest, capsys)
    outs = {}
    for name, runs in (("original", root), ("published", dest)):
        out = tmp_path / f"figures_{name}"
        flags = ["--formats", "png"]
        assert main(["--runs", str(runs), "--out", str(out), *flags]) == 0
        outs[name] = out
        capsys.readouterr()
    drawn = files(outs["original"])
    # the figures this tree has data for, so that a file the copy lacks shows up here
    assert {
        "demo_wagner_training_curves.png", "demo_wagner_boxplots.png", "viscous_vorticity.png",
        "viscous_episodes.png", "summary.md", "viscous_table.md",
    } <= drawn  # fmt: skip
    assert files(outs["published"]) == drawn
    # costs.md counts the unfinished runs too, which publish leaves behind by design
    for name in drawn - {"costs.md"}:  # table text and figure titles (they name the runs drawn)
        text = (outs["published"] / name).read_text()
        assert text == (outs["original"] / name).read_text(), name


def test_published_record_names_no_machine_path(tree, tmp_path, capsys, monkeypatch):
    """A launch with an absolute runs_dir writes that path into config.yaml, command.txt and
    Hydra's record; the published copy writes it relative and names no folder of this
    machine, while the figures' data files are copied byte for byte."""
    root, _ = tree
    run = fx.run_dir(root, "demo", "wagner", "smooth", "pressure", 2, "td3", 0)
    absolute = str(root / "demo")
    (run / "config.yaml").write_text(f"name: demo\nruns_dir: {absolute}\nseed: 0\n")
    command = f"python -m sweep.launch experiment=demo runs_dir={absolute}\n"
    (run / "command.txt").write_text(command)
    (run / ".hydra/overrides.yaml").write_text(f"- experiment=demo\n- runs_dir={absolute}\n")
    (run / ".hydra/config.yaml").write_text(f"runs_dir: {absolute}\nout: {tmp_path}/notes\n")
    monkeypatch.chdir(tmp_path)
    dest = tmp_path / "published"
    publish(root, dest, capsys)
    rel = run.relative_to(root)
    got = {name: (dest / rel / name).read_text() for name in RECORDS}
    assert got["config.yaml"] == "name: demo\nruns_dir: runs/demo\nseed: 0\n"
    assert got["command.txt"] == "python -m sweep.launch experiment=demo runs_dir=runs/demo\n"
    assert got[".hydra/overrides.yaml"] == "- experiment=demo\n- runs_dir=runs/demo\n"
    assert got[".hydra/config.yaml"] == "runs_dir: runs/demo\nout: notes\n"
    for f in files(dest):
        if f.endswith((".yaml", ".txt")):
            assert str(tmp_path) not in (dest / f).read_text(), f
    assert (dest / rel / "evaluations.csv").read_bytes() == (run / "evaluations.csv").read_bytes()
    # publishing again finds nothing to write: the rewritten bytes are what it compares
    assert ": 0 files written," in publish(root, dest, capsys)[-1]


@pytest.mark.parametrize(
    ("absolute", "cwd", "relative"),
    [
        ("/home/me/sweep/runs/study", "/home/me/sweep", "runs/study"),
        ("/home/me/sweep/scratch/study", "/home/me/sweep", "scratch/study"),
        ("/scratch/me/runs/study", "/home/me/sweep", "runs/study"),
        ("/scratch/runs/a/runs/b", "/home/me", "runs/b"),
        ("/scratch/me/study", "/home/me/sweep", "runs/study"),
    ],
)
def test_relative_runs_dir(absolute, cwd, relative):
    from analysis.core.publish import relative_runs_dir

    assert relative_runs_dir(absolute, Path(cwd)) == relative


def test_an_extended_runs_kept_budget_is_published_and_read(tmp_path, capsys):
    """``final@<N>/`` (the tables an extension kept) is copied beside ``final/`` and read
    back as the run's results at N steps; by default the loader reads ``final/`` only."""
    from analysis.core.load import find_runs, load_episodes

    fx.build_budgets(tmp_path / "src")
    assert main(["publish", "--runs", str(tmp_path / "src"), "--to", str(tmp_path / "pub")]) == 0
    run = tmp_path / "pub" / "headline" / "viscous__two_pulses__pressure__m4__td3" / "seed_0"
    assert (run / "final@100000" / "representative" / "episodes.csv").is_file()
    assert (run / "final" / "representative" / "episodes.csv").is_file()
    (done,) = [r for r in find_runs(tmp_path / "pub") if r.path == run]
    every = load_episodes([done], ["representative"], budgets=True)
    assert sorted(zip(every["total_steps"], every["final"], every["return"], strict=True)) == [
        (100_000, "final@100000", 82.0),
        (200_000, "final", 86.0),
    ]
    assert list(load_episodes([done], ["representative"])["total_steps"]) == [200_000]


def test_a_different_run_of_a_published_folder_is_refused_unless_replace(tmp_path, capsys):
    """A run started again from step 0 under the same name (its folder lost with a
    machine) is another policy: publishing it must not replace the published run's rows,
    final evaluations and policy. It is refused with one line naming both runs, the
    command exits 1, the other runs are still published; ``--replace`` replaces it."""
    src, dest = tmp_path / "runs", tmp_path / "pub"
    first = {"started": "2026-12-24T11:42:36"}
    old, seed1 = (
        fx.write_run(src, "headline", *VISCOUS, "td3", seed, finals=fx._table_finals(80.0, -40.0),
                     total_steps=100_000, status=first)
        for seed in (0, 1)
    )  # fmt: skip
    assert main(["publish", "--runs", str(src), "--to", str(dest)]) == 0
    rel = old.relative_to(src)
    published = {f: (dest / rel / f).read_bytes() for f in files(dest / rel)}

    # seed 0 again, from step 0 and to a longer budget; seed 1 changed but the same run
    st = json.loads((old / "status.json").read_text())
    (old / "status.json").write_text(
        json.dumps({**st, "started": "2026-12-24T18:51:38", "total_steps": 200_000})
    )
    for f in (old / "final").rglob("episodes.csv"):
        f.write_text(f.read_text().replace("80.0", "70.0"))
    with open(seed1 / "evaluations.csv", "a") as fh:
        fh.write("50000,one_pulse,1000000,1.0,200,0.1,1.0,0.01,,False,99.0\n")
    capsys.readouterr()
    assert main(["publish", "--runs", str(src), "--to", str(dest)]) == 1
    out, err = capsys.readouterr()
    (line,) = [ln for ln in out.splitlines() if ln.startswith(f"refused {rel}:")]
    assert "started 2026-12-24T11:42:36" in line and "started 2026-12-24T18:51:38" in line
    assert "(1 refused: published copies of other runs)" in out.splitlines()[-1]
    assert f"not published, the published copy being another run: {rel}" in err
    assert "--replace" in err
    assert {f: (dest / rel / f).read_bytes() for f in files(dest / rel)} == published
    assert (dest / seed1.relative_to(src) / "evaluations.csv").read_bytes() == (
        seed1 / "evaluations.csv"
    ).read_bytes()  # the same run of another folder is still updated

    assert main(["publish", "--runs", str(src), "--to", str(dest), "--replace"]) == 0
    st = json.loads((dest / rel / "status.json").read_text())
    assert st["started"] == "2026-12-24T18:51:38" and st["total_steps"] == 200_000
    assert main(["publish", "--runs", str(src), "--to", str(dest)]) == 0  # now the same run
