"""Hydra launcher of the population engine: receives the whole sweep, trains populations.

Selected by ``engine=population`` (``conf/engine/population.yaml`` overrides
``hydra/launcher``). Every job's config is composed as Hydra's basic launcher composes
it and becomes its :class:`~sweep.cell.compose.Cell`, whose folder must be the job's
``hydra.sweep.dir/hydra.sweep.subdir`` (``check_folder``); TD3 cells are grouped by
``sweep.engines.population.engine.compatibility_key`` into populations of at most
``engine.max_population`` members (``run_population``), and every other job (baselines)
runs as a single SB3-engine run. Populations run one after another in this process, or
side by side in ``processes`` worker processes. The engine's settings are the job's own
``engine`` keys (one definition: ``sweep.cell.config.EngineConf``).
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

log = logging.getLogger("sweep.engines.population")


@dataclass
class PopulationLauncherConf:
    _target_: str = "hydra_plugins.sweep_population_launcher.population_launcher.PopulationLauncher"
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


def _log_like_a_job() -> None:
    """The jobs run in this process: their ``sweep.*`` lines look as a job's do
    (``[time][logger][LEVEL] - message``), warnings included."""
    sweep_log = logging.getLogger("sweep")
    if not any(getattr(h, "_sweep_job", False) for h in sweep_log.handlers):
        handler = logging.StreamHandler()
        handler.setFormatter(
            logging.Formatter("[%(asctime)s][%(name)s][%(levelname)s] - %(message)s")
        )
        handler._sweep_job = True  # type: ignore[attr-defined]
        sweep_log.addHandler(handler)
        sweep_log.setLevel(logging.INFO)
        sweep_log.propagate = False


def _train_group(cells, engine, command) -> list[dict]:
    from sweep.engines.population.engine import run_population
    from sweep.ledger.signals import stop_on_signals

    with stop_on_signals():
        return run_population(cells, engine, command)


def _single(cell, command) -> dict:
    from sweep.engines.sb3.train import run
    from sweep.ledger.signals import stop_on_signals

    with stop_on_signals():
        return run(cell, command)


class Requeueable:
    """A population (or single run) as a submitit job that SLURM's pre-timeout signal
    requeues: submitit calls :meth:`checkpoint`, submits the same call again and requeues
    the job; the members resume from their latest checkpoints, as on a relaunch. (submitit
    requeues only a callable with a ``checkpoint`` method; a plain function would end at
    the signal, "timed-out and not checkpointable".)"""

    def __init__(self, fn) -> None:
        self.fn = fn

    def __call__(self, *args):
        _log_like_a_job()  # in a SLURM task too: its log shows the runs' resume and progress
        return self.fn(*args)

    def checkpoint(self, *args):
        import submitit

        return submitit.helpers.DelayedSubmission(self, *args)


class PopulationLauncher(Launcher):
    def __init__(
        self,
        processes: int = 1,
        submitit: str | None = None,
        n_jobs: int | None = None,
        **queue: Any,
    ) -> None:
        cores = os.cpu_count() or 1
        if n_jobs:  # launcher=joblib: its n_jobs (−1: all cores) sets the processes
            processes = n_jobs if n_jobs > 0 else cores + 1 + n_jobs
        self.processes = max(1, int(processes))
        self.cores = cores
        if submitit not in (None, "local", "slurm"):
            raise ValueError(f"hydra.launcher.submitit must be local or slurm, got {submitit!r}")
        self.submitit = submitit
        self.queue = queue
        self.config: DictConfig | None = None  # set by setup, before any launch
        self.hydra_context: Any = None

    def setup(self, *, hydra_context, task_function, config: DictConfig) -> None:
        self.config, self.hydra_context = config, hydra_context

    def _jobs(self, job_overrides, initial_job_idx):
        from sweep.cell.compose import check_folder, compose  # noqa: PLC0415 (loads before sweep)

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
            cell = compose(task)
            check_folder(cell, out)
            jobs.append((idx, list(overrides), sweep_config, cell, out))
        return jobs

    def _tasks(self, jobs, command):
        """(function, arguments, jobs) per population chunk and per single run."""
        import dataclasses  # noqa: PLC0415

        from sweep.base.config_errors import ConfigError  # noqa: PLC0415
        from sweep.engines.population.engine import compatibility_key, population_refusal

        groups: dict[tuple, list] = {}
        singles = []
        for job in jobs:
            cell = job[3]
            if not cell.trained:
                singles.append(job)
                continue
            why = population_refusal(cell)
            if why is not None:
                raise ConfigError(why)
            groups.setdefault(compatibility_key(cell), []).append(job)
        engine = jobs[0][3].config.engine if jobs else None
        if engine is not None and engine.threads == 0 and self.processes > 1:
            # share the cores, never oversubscribe
            engine = dataclasses.replace(engine, threads=max(1, self.cores // self.processes))
        size = max(1, engine.max_population if engine is not None else 1)
        chunks = [g[i : i + size] for g in groups.values() for i in range(0, len(g), size)]
        log.info(
            "%d jobs: %d populations (at most %d members) and %d single runs",
            len(jobs),
            len(chunks),
            size,
            len(singles),
        )
        return [(_train_group, ([j[3] for j in c], engine, command), c) for c in chunks] + [
            (_single, (j[3], command), [j]) for j in singles
        ]

    def launch(self, job_overrides: Sequence[Sequence[str]], initial_job_idx: int):
        from sweep.ledger.signals import as_interrupted

        assert self.config is not None, "Hydra calls setup before launch"
        setup_globals()
        configure_log(self.config.hydra.hydra_logging, self.config.hydra.verbose)
        _log_like_a_job()
        Path(str(self.config.hydra.sweep.dir)).mkdir(parents=True, exist_ok=True)
        jobs = self._jobs(job_overrides, initial_job_idx)
        command = "python -m sweep.launch " + " ".join(shlex.quote(a) for a in sys.argv[1:])
        results: dict[int, object] = {}
        tasks = self._tasks(jobs, command)
        if self.submitit is not None:
            executor = self._executor()
            with executor.batch():
                submitted = [
                    (executor.submit(Requeueable(fn), *args), members)
                    for fn, args, members in tasks
                ]
            for job, members in submitted:
                self._collect(results, members, None, None, job)
        elif self.processes == 1:
            try:
                for fn, args, members in tasks:
                    self._collect(results, members, fn, args)
            except BaseException as exc:  # the members say interrupted; a relaunch resumes
                stop = as_interrupted(exc)
                if stop is None:
                    raise
                log.warning("%s; status.json says interrupted, relaunch to resume", stop)
                raise SystemExit(128 + stop.signum) from None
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
        from sweep.ledger.signals import as_interrupted

        try:
            out = future.result() if future is not None else fn(*args)
        except Exception as exc:  # one failed population does not stop the others
            stop = as_interrupted(exc)
            if stop is not None:  # a signal that a library turned into another error
                raise stop from None
            log.error("%s failed: %s", [str(m[4]) for m in members], exc)
            for m in members:
                results[m[0]] = exc
            return
        outs = out if isinstance(out, list) else [out]
        for m, st in zip(members, outs, strict=True):
            results[m[0]] = st.get("steps")
