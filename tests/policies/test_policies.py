"""``sweep.policies`` on a smoke-trained Wagner run: ``analysis publish`` writes its policy and
model card, the published copy replays the run's final episodes bit for bit, ``python -m
sweep.evaluate policy=…`` prints the card's numbers, ``render=true`` draws, and the size
budget refuses a publish that would pass it."""

from __future__ import annotations

import json
import shutil

import numpy as np
import pandas as pd
import pytest

from tests.conftest import ROOT, launch
from tests.policies.test_published import _check_replay, _replay, plain_sb3_actor

CELL = "wagner_boxplots/wagner__smooth__full_wake__m2__td3/seed_0"


@pytest.fixture(scope="module")
def published(tmp_path_factory):
    """(source run folder, its published copy) of a smoke-scale Wagner boxplot cell."""
    from analysis.__main__ import main

    root = tmp_path_factory.mktemp("policies")
    runs = root / "runs"
    r = launch("experiment=wagner_boxplots", "disturbance=smooth", "scale=smoke",
               f"runs_dir={runs}", timeout=900)  # fmt: skip
    assert r.returncode == 0, r.stderr[-2000:]
    assert main(["publish", "--runs", str(runs), "--to", str(root / "pub")]) == 0
    return runs / CELL, root / "pub" / CELL


def test_publish_writes_the_policy_and_its_card(published):
    src, pub = published
    assert sorted(p.name for p in (pub / "policy").iterdir()) == [
        "README.md",
        "policy.json",
        "policy.safetensors",
    ]
    assert not list(pub.rglob("*.zip")) and not (pub / "checkpoints").exists()
    spec = json.loads((pub / "policy" / "policy.json").read_text())
    assert spec["sb3_class"] == "stable_baselines3.td3.policies.Actor"
    assert spec["kwargs"]["net_arch"] == [64, 64]  # scale=smoke's actor
    # the actor alone: its float32 parameters and a small header
    import stable_baselines3

    model = stable_baselines3.TD3.load(src / "model.zip", device="cpu")
    n = sum(p.numel() for p in model.policy.actor.parameters())
    size = (pub / "policy" / "policy.safetensors").stat().st_size
    assert 4 * n < size < 4 * n + 2000
    # its deterministic actions are the trained model's, bit for bit
    actor = plain_sb3_actor(pub / "policy")
    obs = np.random.default_rng(1).normal(0, 1, (256, actor.observation_space.shape[0]))
    obs = obs.astype(np.float32)
    np.testing.assert_array_equal(
        actor.predict(obs, deterministic=True)[0], model.predict(obs, deterministic=True)[0]
    )


def test_the_model_card_follows_the_run(published):
    from tests.policies.test_published import test_model_card_front_matter_and_return_table

    test_model_card_front_matter_and_return_table(published[1] / "policy")


def test_the_published_copy_replays_the_final_episodes_bit_for_bit(published):
    for label in ("smooth", "impulsive"):
        policy, recorded, replayed = _replay(published[1] / "policy", label)
        assert policy.card["host_class"]  # this host trained it: bit for bit
        _check_replay(policy, recorded, replayed)


def test_a_changed_weight_fails_the_replay(published, tmp_path):
    """The replay check can fail: one weight moved by one float32 ulp."""
    from safetensors.torch import load_file, save_file

    copy = tmp_path / "pub" / CELL  # where its config.yaml says a run of its cell lies
    shutil.copytree(published[1], copy)
    weights = copy / "policy" / "policy.safetensors"
    state = load_file(weights)
    key = next(k for k in state if k.endswith("weight"))
    w = state[key].numpy().copy()
    w.flat[0] = np.nextafter(w.flat[0], np.float32(np.inf))
    import torch

    state[key] = torch.from_numpy(w)
    save_file(state, weights)
    with pytest.raises(AssertionError):
        _check_replay(*_replay(copy / "policy", "smooth"))


def test_evaluate_policy_prints_the_cards_row_and_renders(published, tmp_path):
    pub = published[1]
    out = tmp_path / "render"
    r = launch(f"policy={pub}", "disturbance=smooth", "episodes=100", "render=true",
               f"out={out}", module="sweep.evaluate", timeout=600)  # fmt: skip
    assert r.returncode == 0, r.stderr[-2000:]
    card = (pub / "policy" / "README.md").read_text()
    (row,) = [ln for ln in card.splitlines() if ln.startswith("| smooth |")]
    assert row in r.stdout.splitlines()  # the same episodes, the same numbers
    (png,) = out.glob("episodes_smooth.png")
    from PIL import Image

    image = np.asarray(Image.open(png).convert("L"))
    assert image.shape[0] > 400 and image.std() > 10  # drawn, not blank


def test_evaluate_policy_on_another_disturbance_and_a_perturbation(published):
    pub = published[1]
    r = launch(f"policy={pub}", "disturbance=impulsive", "episodes=20", "+perturb=[sensor_noise]",
               "perturb.sensor_noise.sigma=0.2", module="sweep.evaluate")  # fmt: skip
    assert r.returncode == 0, r.stderr[-2000:]
    (row,) = [ln for ln in r.stdout.splitlines() if ln.startswith("| impulsive+sensor_noise")]
    assert row.startswith("| impulsive+sensor_noise-sigma0.2 | 20 | ")
    clean = pd.read_csv(pub / "final" / "impulsive" / "episodes.csv")["return"].head(20).mean()
    assert float(row.split("|")[3]) != pytest.approx(clean, abs=1e-3)  # the noise acted


def test_publish_refuses_to_pass_the_size_budget(published, tmp_path, capsys):
    from analysis.__main__ import main

    runs = published[0].parents[2]
    dest = tmp_path / "pub"
    assert main(["publish", "--runs", str(runs), "--to", str(dest), "--max-total-mb", "0.05"]) == 2
    err = capsys.readouterr().err
    assert "over its budget of 0.05 MB" in err and "nothing written" in err
    assert not dest.exists() or not any(dest.rglob("*"))


def test_rules_of_the_house_hold_for_the_published_tree():
    """results/ stays under its budget (what the README states)."""
    from analysis.core.publish import MAX_TOTAL_BYTES

    size = sum(p.stat().st_size for p in (ROOT / "results").rglob("*") if p.is_file())
    assert size < MAX_TOTAL_BYTES
    assert not list((ROOT / "results").rglob("*.zip"))
    assert not list((ROOT / "results").rglob("*.pkl"))


def test_the_same_model_exports_the_same_bytes_in_every_process(published):
    """Publishing a run again rewrites nothing: the weights file's bytes (and so the sha256
    in policy.json and the card) do not depend on the process that writes them."""
    import subprocess
    import sys

    src, _ = published
    code = (
        "import hashlib, sys; from sweep.policies import export; "
        "print(hashlib.sha256(export(sys.argv[1])['policy.safetensors']).hexdigest())"
    )
    digests = {
        subprocess.run(
            [sys.executable, "-c", code, str(src / "model.zip")],
            capture_output=True, text=True, check=True, timeout=300,
        ).stdout.strip()
        for _ in range(6)
    }  # fmt: skip
    assert len(digests) == 1, digests
