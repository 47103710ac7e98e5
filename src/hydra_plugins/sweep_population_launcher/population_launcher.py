"""Hydra launcher of the population engine: receives the whole sweep, trains populations.

Selected by ``engine=population`` (``conf/engine/population.yaml`` overrides
``hydra/launcher``). Every job's config is composed as Hydra's basic launcher composes
it, and its run folder is the job's ``hydra.sweep.dir/hydra.sweep.subdir``; TD3 jobs are
grouped by ``sweep.population.engine.compatibility_key`` into populations of at most
``max_population`` members (``run_population``), and every other job (baselines, the
viscous env) runs as a single run (``run_cell``). Populations run one after another in
this process, or side by side in ``processes`` worker processes.
"""

import copy
import logging
import os
import shlex
import sys
from collections.abc import Sequence
from concurrent.futures import ProcessPoolExecutor
from dataclasses import dataclass
from multiprocessing import get_context
from pathlib import Path
from typing import Any

from hydra.core.config_store import ConfigStore
from hydra.core.hydra_config import HydraConfig
from hydra.core.utils import JobReturn, JobStatus, configure_log, setup_globals
from hydra.plugins.launcher import Launcher
from omegaconf import DictConfig, OmegaConf, open_dict, read_write

log = logging.getLogger("sweep.population")


@dataclass
class PopulationLauncherConf:
    _target_: str = "hydra_plugins.sweep_population_launcher.population_launcher.PopulationLauncher"
    device: str = "auto"
    precision: str = "fp32"
    max_population: int = 30
    threads: int = 0
    processes: int = 1
    # One submitit job per population (and per single run): None | local | slurm. The
    # fields below take the `launcher` group's values (conf/launcher/slurm*.yaml).
    submitit: str | None = None
    submitit_folder: str | None = None
    timeout_min: int = 60
    cpus_per_task: int | None = None
    gpus_per_node: int | None = None
    mem_gb: int | None = None
    tasks_per_node: int = 1
    nodes: int = 1
    partition: str | None = None
    array_parallelism: int = 256
    max_num_timeout: int = 0
    # Seconds before the time limit SLURM sends the pre-timeout signal; submitit requeues
    # the job and its populations resume from their latest checkpoints.
    signal_delay_s: int | None = None
    # The joblib launcher's keys (launcher=joblib): n_jobs > 0 sets ``processes``.
    n_jobs: int | None = None
    backend: str | None = None
    prefer: str | None = None


ConfigStore.instance().store(
    group="hydra/launcher", name="sweep_population", node=PopulationLauncherConf, provider="sweep"
)


def _train_group(cfgs, dirs, engine, command) -> list[dict]:
    from sweep.population.engine import run_population

    return run_population(cfgs, dirs, engine, command)


def _single(cfg, out_dir, command) -> dict:
    from sweep.training.run import run_cell

    return run_cell(cfg, out_dir, command)


class PopulationLauncher(Launcher):
    def __init__(
        self,
        device: str = "auto",
        precision: str = "fp32",
        max_population: int = 30,
        threads: int = 0,
        processes: int = 1,
        submitit: str | None = None,
        n_jobs: int | None = None,
        **queue: Any,
    ) -> None:
        from sweep.population.engine import EngineConf

        self.engine = EngineConf(
            device=device, precision=precision, max_population=max_population, threads=threads
        )
        cores = os.cpu_count() or 1
        if n_jobs:  # launcher=joblib: its n_jobs (−1: all cores) sets the processes
            processes = n_jobs if n_jobs > 0 else cores + 1 + n_jobs
        self.processes = max(1, int(processes))
        if threads == 0 and self.processes > 1:  # share the cores, never oversubscribe
            self.engine.threads = max(1, cores // self.processes)
        if submitit not in (None, "local", "slurm"):
            raise ValueError(f"hydra.launcher.submitit must be local or slurm, got {submitit!r}")
        self.submitit = submitit
        self.queue = queue
        self.config = None
        self.hydra_context = None

    def setup(self, *, hydra_context, task_function, config: DictConfig) -> None:
        self.config, self.hydra_context = config, hydra_context

    def _jobs(self, job_overrides, initial_job_idx):
        from sweep.launch import resolve_config  # noqa: PLC0415 (the plugin loads before sweep)

        jobs = []
        for i, overrides in enumerate(job_overrides):
            idx = initial_job_idx + i
            sweep_config = self.hydra_context.config_loader.load_sweep_config(
                self.config, list(overrides)
            )
            with open_dict(sweep_config):
                sweep_config.hydra.job.id = idx
                sweep_config.hydra.job.num = idx
            HydraConfig.instance().set_config(sweep_config)
            out = Path(str(OmegaConf.select(sweep_config, "hydra.sweep.dir"))) / str(
                OmegaConf.select(sweep_config, "hydra.sweep.subdir")
            )
            task = copy.deepcopy(sweep_config)  # what Hydra's run_job gives the task function
            with read_write(task), open_dict(task):
                del task["hydra"]
            jobs.append((idx, list(overrides), sweep_config, resolve_config(task), out))
        return jobs

    def launch(self, job_overrides: Sequence[Sequence[str]], initial_job_idx: int):
        from sweep.population.engine import compatibility_key

        setup_globals()
        configure_log(self.config.hydra.hydra_logging, self.config.hydra.verbose)
        Path(str(self.config.hydra.sweep.dir)).mkdir(parents=True, exist_ok=True)
        jobs = self._jobs(job_overrides, initial_job_idx)
        command = "python -m sweep.launch " + " ".join(shlex.quote(a) for a in sys.argv[1:])
        groups: dict[tuple, list] = {}
        singles = []
        for job in jobs:
            cfg = job[3]
            if cfg.agent.name == "td3" and cfg.env.name == "wagner":  # the batched env
                groups.setdefault(compatibility_key(cfg), []).append(job)
            else:
                singles.append(job)
        size = max(1, self.engine.max_population)
        chunks = [g[i : i + size] for g in groups.values() for i in range(0, len(g), size)]
        log.info(
            "%d jobs: %d populations (at most %d members) and %d single runs",
            len(jobs),
            len(chunks),
            size,
            len(singles),
        )
        results: dict[int, object] = {}
        tasks = [
            (_train_group, ([j[3] for j in c], [j[4] for j in c], self.engine, command), c)
            for c in chunks
        ] + [(_single, (j[3], j[4], command), [j]) for j in singles]
        if self.submitit is not None:
            executor = self._executor()
            with executor.batch():
                submitted = [(executor.submit(fn, *args), members) for fn, args, members in tasks]
            for job, members in submitted:
                self._collect(results, members, None, None, job)
        elif self.processes == 1:
            for fn, args, members in tasks:
                self._collect(results, members, fn, args)
        else:
            with ProcessPoolExecutor(self.processes, mp_context=get_context("spawn")) as pool:
                futures = [(pool.submit(fn, *args), members) for fn, args, members in tasks]
                for fut, members in futures:
                    self._collect(results, members, None, None, fut)
        returns = []
        for idx, overrides, sweep_config, _, out in jobs:
            ret = JobReturn(overrides=overrides, cfg=sweep_config, hydra_cfg=sweep_config)
            ret.working_dir = str(out)
            ret.task_name = sweep_config.hydra.job.name
            value = results[idx]
            if isinstance(value, BaseException):
                ret.status, ret._return_value = JobStatus.FAILED, value
            else:
                ret.status, ret._return_value = JobStatus.COMPLETED, value
            returns.append(ret)
        return returns

    def _executor(self):
        """A submitit executor: one job per population, the queue settings of ``launcher``."""
        import submitit

        q = self.queue
        folder = q.get("submitit_folder") or str(
            Path(str(self.config.hydra.sweep.dir)) / ".submitit/%j"
        )
        init = {"folder": folder}
        if self.submitit == "slurm":
            init["slurm_max_num_timeout"] = q.get("max_num_timeout", 0)
        executor = submitit.AutoExecutor(cluster=self.submitit, **init)
        params = {
            k: q[k]
            for k in (
                "timeout_min",
                "cpus_per_task",
                "gpus_per_node",
                "mem_gb",
                "nodes",
                "tasks_per_node",
            )
            if q.get(k) is not None
        }
        if self.submitit == "slurm":
            if q.get("partition") is not None:
                params["slurm_partition"] = q["partition"]
            params["slurm_array_parallelism"] = q.get("array_parallelism", 256)
            if q.get("signal_delay_s") is not None:
                params["slurm_signal_delay_s"] = q["signal_delay_s"]
        executor.update_parameters(**params)
        return executor

    @staticmethod
    def _collect(results, members, fn, args, future=None) -> None:
        try:
            out = future.result() if future is not None else fn(*args)
        except Exception as exc:  # one failed population does not stop the others
            log.error("%s failed: %s", [str(m[4]) for m in members], exc)
            for m in members:
                results[m[0]] = exc
            return
        outs = out if isinstance(out, list) else [out]
        for m, st in zip(members, outs, strict=True):
            results[m[0]] = st.get("steps")
