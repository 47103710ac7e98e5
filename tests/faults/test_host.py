"""``status.json`` records the launch's CPU (model, AVX2/AVX-512/AMX flags), outside the
run's identity: a folder written before these fields existed still resumes."""

import json
import platform
from pathlib import Path

import pytest
import yaml
from hydra import compose, initialize_config_dir

from sweep import launch
from sweep.cell import compose as compose_mod
from sweep.engines.sb3.train import run
from sweep.ledger import host, identity
from tests.faults import harness

XEON_AMX = """processor\t: 0
vendor_id\t: GenuineIntel
model name\t: Intel(R) Xeon(R) Platinum 8481C CPU @ 2.70GHz
flags\t\t: fpu sse2 avx fma avx2 avx512f avx512dq avx512_bf16 avx512_vnni amx_bf16 amx_tile amx_int8
processor\t: 1
model name\t: something else
"""
EPYC_AVX2 = {"Model name": "AMD EPYC 7B12", "Flags": "fpu sse2 avx fma avx2 bmi2"}


def test_parse_keeps_the_model_and_only_the_relevant_flags_in_a_fixed_order():
    amx = host.parse({}, host._key_values(XEON_AMX))  # no lscpu: /proc/cpuinfo's first CPU
    assert amx["model"] == "Intel(R) Xeon(R) Platinum 8481C CPU @ 2.70GHz"
    assert amx["flags"] == [
        "avx2", "fma", "avx512f", "avx512_vnni", "avx512_bf16", "amx_tile", "amx_bf16", "amx_int8"
    ]  # fmt: skip
    assert amx["isa"] == "AMX" and amx["cores"] >= 1
    epyc = host.parse(EPYC_AVX2, host._key_values(XEON_AMX))  # lscpu wins over cpuinfo
    assert epyc["model"] == "AMD EPYC 7B12" and epyc["flags"] == ["avx2", "fma"]
    assert epyc["isa"] == "AVX2"
    assert host.isa_level(["avx2", "avx512f"]) == "AVX-512" and host.isa_level([]) == "below AVX2"


def test_parse_keeps_the_cpu_family_and_model_number_where_given():
    zen3 = host.parse({**EPYC_AVX2, "CPU family": "25", "Model": "1"}, {})
    assert zen3["family"] == "25.1" and zen3["model"] == "AMD EPYC 7B12"
    cpuinfo = host._key_values(XEON_AMX + "cpu family\t: 6\nmodel\t\t: 143\n")
    assert host.parse({}, cpuinfo)["family"] == "6.143"  # /proc/cpuinfo where no lscpu
    assert "family" not in host.parse(EPYC_AVX2, {})  # neither says: not made up
    assert host.parse({"CPU family": "25", "Model": "-"}, {})["family"] == "25.?"


def test_this_hosts_cpu_agrees_with_proc_cpuinfo():
    info = host.cpu_info()
    cpuinfo = Path("/proc/cpuinfo")
    if not cpuinfo.exists():  # not Linux: lscpu and /proc/cpuinfo are both absent
        assert info["flags"] == [] and info["isa"] == "below AVX2"
        return
    fields = host._key_values(cpuinfo.read_text())
    have = set(fields.get("flags", "").split())
    assert set(info["flags"]) == have & set(host.RELEVANT_FLAGS)
    # lscpu's model name is /proc/cpuinfo's (lscpu reads it there on x86)
    assert info["model"].split() == fields.get("model name", info["model"]).split()
    if "cpu family" in fields:  # x86: lscpu's CPU family and Model are cpuinfo's
        assert info["family"] == f"{fields['cpu family']}.{fields.get('model', '?')}"


def test_launch_hosts_accumulate_and_mark_unrecorded_launches():
    here = host.host_label(platform.node(), host.cpu_info())
    assert host.launch_fields({})["launch_hosts"] == [here]
    assert host.launch_fields({"launch_hosts": [here], "launches": 3})["launch_hosts"] == [here]
    # an old folder that launched twice before hosts were recorded
    old = host.launch_fields({"launches": 2, "host": "vm"})
    assert old["launch_hosts"] == [host.NOT_RECORDED, here]
    assert old["cpu"] == host.cpu_info() and old["cpu"] is not host.cpu_info()
    moved = host.launch_fields({"launch_hosts": ["other: AMD EPYC (AVX2)"], "launches": 1})
    assert moved["launch_hosts"] == ["other: AMD EPYC (AVX2)", here]


def _baseline_cell(runs: Path):
    overrides = ["agent=lqg", "obs=pressure", "memory=2", "scale=smoke", "seed=5"]
    overrides.append("final_evals=[{disturbance: smooth, episodes: 2}]")
    with initialize_config_dir(config_dir=launch.CONF_DIR, version_base="1.3"):
        node = compose("config", overrides=overrides)
    return compose_mod.compose(node, runs_dir=runs)


def _as_old(status_file: Path, state: str, phase: str) -> dict:
    """``status.json`` as a launch before the host fields wrote it."""
    st = json.loads(status_file.read_text())
    for key in ("cpu", "launch_hosts"):
        st.pop(key)
    st["state"], st["phase"] = state, phase
    status_file.write_text(json.dumps(st))
    return st


def test_a_folder_without_the_host_fields_is_launched_again_as_the_same_run(tmp_path):
    cell = _baseline_cell(tmp_path)
    st = run(cell)
    assert st["state"] == "done" and st["cpu"] == host.cpu_info()
    status_file = cell.folder / "status.json"
    config = (cell.folder / "config.yaml").read_text()
    keys = {k.rsplit(".", 1)[-1] for k in identity.flat(yaml.safe_load(config))}
    assert not keys & {"cpu", "launch_hosts", "host"}  # the identity is config.yaml's
    here = host.host_label(platform.node(), host.cpu_info())
    _as_old(status_file, "interrupted", "training")
    again = run(cell)  # the identity check passes; the baseline is evaluated again
    assert again["state"] == "done" and again["launches"] == 2
    assert again["launch_hosts"] == [host.NOT_RECORDED, here]
    assert (cell.folder / "config.yaml").read_text() == config
    # stopped during its final evaluations: the launch that writes them records its host
    _as_old(status_file, "finals", "finals")
    (cell.folder / "final/smooth/episodes.csv").unlink()
    finals = run(cell)
    assert finals["state"] == "done" and finals["launches"] == 2  # no training launch
    assert finals["launch_hosts"] == [host.NOT_RECORDED, here] and finals["cpu"]["model"]
    assert (cell.folder / "final/smooth/episodes.csv").exists()


@pytest.mark.slow
def test_an_old_td3_folder_resumes_from_its_checkpoint_and_records_the_host(tmp_path):
    args = (*harness.SHORT[:5], "scale.eval_every=100", "progress=off", "seed=2")
    first = harness.launch(args, tmp_path, more=["total_steps=200", "keep_replay_buffer=true"])
    assert first.returncode == 0, first.stderr[-2000:]
    d = harness.folder(tmp_path)
    _as_old(d / "status.json", "done", "finals")
    longer = harness.launch(args, tmp_path, more=["total_steps=300"])
    assert longer.returncode == 0, longer.stderr[-2000:]
    assert "continue to total_steps=300" in longer.stdout + longer.stderr
    st = json.loads((d / "status.json").read_text())
    assert st["state"] == "done" and st["steps"] == 300
    assert st["launch_hosts"][0] == host.NOT_RECORDED and st["cpu"]["model"]
