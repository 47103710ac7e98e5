"""The host a launch runs on, as ``status.json`` records it (``docs/run-folder.md``).

What a run costs depends on the CPU more than on anything else the run folder holds: the
same TD3 update is ≈ 5× faster on a core with AVX-512 and AMX than on an AVX2-only one
(``bench/README.md``). :func:`cpu_info` reads ``lscpu``'s model name (``/proc/cpuinfo``'s
``model name`` where ``lscpu`` is missing) and the instruction-set flags that decide the
matmul speed, so that ``python -m analysis costs`` can group runs by the machine they ran
on. None of it is part of the run's identity (:mod:`sweep.ledger.identity` compares
``config.yaml`` only): a run resumed on another host is the same run.
"""

from __future__ import annotations

import functools
import os
import platform
import subprocess
from pathlib import Path
from typing import Any

#: The flags recorded, in this order when present: what torch's CPU kernels dispatch on.
RELEVANT_FLAGS: tuple[str, ...] = (
    "avx2",
    "fma",
    "avx512f",
    "avx512_vnni",
    "avx512_bf16",
    "avx512_fp16",
    "amx_tile",
    "amx_bf16",
    "amx_int8",
    "amx_fp16",
)


def _lscpu() -> dict[str, str]:
    """``lscpu``'s ``key: value`` lines ({} when it cannot be run)."""
    try:
        out = subprocess.run(
            ["lscpu"],
            capture_output=True,
            text=True,
            timeout=5,
            env={**os.environ, "LC_ALL": "C"},
        ).stdout
    except (OSError, subprocess.SubprocessError):
        return {}
    return _key_values(out)


def _key_values(text: str) -> dict[str, str]:
    """The first ``key: value`` of each key in ``text`` (lscpu and /proc/cpuinfo style)."""
    found: dict[str, str] = {}
    for line in text.splitlines():
        key, sep, value = line.partition(":")
        if sep and key.strip() and key.strip() not in found:
            found[key.strip()] = value.strip()
    return found


def _proc_cpuinfo(path: Path = Path("/proc/cpuinfo")) -> dict[str, str]:
    try:
        return _key_values(path.read_text())
    except OSError:
        return {}


def isa_level(flags: tuple[str, ...] | list[str]) -> str:
    """``AMX``, ``AVX-512``, ``AVX2`` or ``below AVX2``: the widest matmul path of ``flags``."""
    have = set(flags)
    if "amx_tile" in have:
        return "AMX"
    if "avx512f" in have:
        return "AVX-512"
    if "avx2" in have:
        return "AVX2"
    return "below AVX2"


def _family(lscpu: dict[str, str], cpuinfo: dict[str, str]) -> str | None:
    """``<CPU family>.<model>`` (lscpu's ``CPU family`` and ``Model``, /proc/cpuinfo's ``cpu
    family`` and ``model``), or None where neither says: one model name ("AMD EPYC") covers
    CPU generations that run the same work at very different speeds."""
    family = lscpu.get("CPU family") or cpuinfo.get("cpu family")
    number = lscpu.get("Model") or cpuinfo.get("model")
    if not family or not family.strip().isdigit():
        return None
    number = number.strip() if number and number.strip().isdigit() else "?"
    return f"{family.strip()}.{number}"


def parse(lscpu: dict[str, str], cpuinfo: dict[str, str]) -> dict[str, Any]:
    """``{"model", "family", "flags", "isa", "cores"}`` from lscpu's and /proc/cpuinfo's
    fields (``family`` only where they give it)."""
    model = lscpu.get("Model name") or cpuinfo.get("model name") or platform.processor()
    flag_line = lscpu.get("Flags") or cpuinfo.get("flags") or ""
    present = set(flag_line.split())
    flags = [f for f in RELEVANT_FLAGS if f in present]
    try:
        cores = len(os.sched_getaffinity(0))
    except (AttributeError, OSError):  # not on Linux
        cores = os.cpu_count() or 0
    info: dict[str, Any] = {"model": model or "unknown"}
    family = _family(lscpu, cpuinfo)
    if family:
        info["family"] = family
    return {**info, "flags": flags, "isa": isa_level(flags), "cores": cores}


@functools.cache
def cpu_info() -> dict[str, Any]:
    """This host's CPU: model name, relevant flags (:data:`RELEVANT_FLAGS`), ISA level, cores
    usable by this process. Read once per process."""
    return parse(_lscpu(), _proc_cpuinfo())


#: ``launch_hosts`` entry for launches made before hosts were recorded
NOT_RECORDED = "not recorded"


def host_label(node: str, cpu: dict[str, Any]) -> str:
    """``<node>: <model> (<isa>)``, one launch's host as a line."""
    return f"{node}: {cpu.get('model', 'unknown')} ({cpu.get('isa', '?')})"


def launch_fields(status: dict[str, Any]) -> dict[str, Any]:
    """The ``status.json`` fields of this launch's host: ``cpu`` (this launch's) and
    ``launch_hosts`` (every distinct host of the run's launches, in order; more than one
    when the run was resumed elsewhere, which ``analysis costs`` reports as mixed).
    ``status``: the status before this launch; a folder written before hosts were recorded
    that had launched already gets ``not recorded`` for its earlier launches."""
    cpu = cpu_info()
    here = host_label(platform.node(), cpu)
    hosts = [h for h in status.get("launch_hosts") or [] if isinstance(h, str)]
    if not hosts and int(status.get("launches") or 0) > 0:
        hosts.append(NOT_RECORDED)
    if here not in hosts:
        hosts.append(here)
    return {"cpu": dict(cpu), "launch_hosts": hosts}
