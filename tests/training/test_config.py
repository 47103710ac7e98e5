"""Every config group option composes and instantiates; TD3 receives exactly SPEC §4."""

from pathlib import Path

import numpy as np
import pytest
from hydra import compose, initialize_config_dir
from omegaconf import OmegaConf

from sweep.config import SweepConfig, cell_dir, env_spec, register, validate
from sweep.config_errors import ConfigError
from sweep.launch import CONF_DIR
from sweep.training.agents import td3_kwargs

register()
GROUPS = ("env", "disturbance", "obs", "agent", "scale", "fidelity", "launcher", "experiment")


def options(group):
    return sorted(p.stem for p in (Path(CONF_DIR) / group).glob("*.yaml"))


def load(*overrides) -> SweepConfig:
    with initialize_config_dir(config_dir=CONF_DIR, version_base="1.3"):
        cfg = compose("config", overrides=list(overrides))
    return OmegaConf.to_object(cfg)


def test_every_group_has_options():
    for g in GROUPS:
        assert options(g), g


@pytest.mark.parametrize("group", GROUPS)
def test_every_option_composes_validates_and_instantiates(group):
    from sweep.envs import make_env
    from sweep.training.agents import baseline_controller

    for opt in options(group):
        if opt.startswith("default_for_"):
            continue
        over = [f"{group}={opt}"]
        if group == "disturbance":
            over.append(f"env={'viscous' if opt in VISCOUS_DIST else 'wagner'}")
        if group == "obs" and opt == "full_wake":
            over.append("env=wagner")
        cfg = load(*over)
        validate(cfg)
        assert cell_dir(cfg).count("/") == 2
        if cfg.env.name == "wagner":
            env = make_env(**env_spec(cfg))
            env.reset(seed=0)
            env.step(np.zeros(1))
            if cfg.agent.name == "td3":
                assert td3_kwargs(cfg)["learning_starts"] == cfg.scale.learning_starts
            else:
                baseline_controller(cfg).reset(1)


VISCOUS_DIST = {
    "one_pulse", "two_pulses", "three_pulses", "representative", "extreme", "extreme_ax3"
}  # fmt: skip


SPEC_TD3 = dict(
    policy="MlpPolicy",
    learning_rate=1e-3,
    buffer_size=1_000_000,
    learning_starts=10_000,
    batch_size=256,
    tau=0.005,
    gamma=0.98,
    train_freq=(1, "episode"),
    gradient_steps=-1,
    policy_delay=2,
    target_noise_clip=0.5,
    policy_kwargs={"net_arch": [400, 300]},
)


@pytest.mark.parametrize("fidelity, target_noise", [("paper", 0.1), ("authors_code", 0.2)])
def test_td3_kwargs_equal_spec(fidelity, target_noise):
    cfg = load("agent=td3", f"fidelity={fidelity}", "scale=paper", "seed=7")
    kw = td3_kwargs(cfg)
    for k, v in SPEC_TD3.items():
        assert kw[k] == v, k
    assert kw["target_policy_noise"] == target_noise
    noise = kw["action_noise"]
    np.testing.assert_array_equal(noise._mu, [0.0])
    np.testing.assert_array_equal(noise._sigma, [0.1])
    assert kw["seed"] == 7 and kw["replay_buffer_kwargs"]["handle_timeout_termination"]
    from stable_baselines3 import TD3

    from sweep.envs import make_env

    model = TD3(env=make_env(**env_spec(cfg)), **kw)  # SB3 accepts them all
    assert model.train_freq.frequency == 1 and model.train_freq.unit.value == "episode"
    assert model.gradient_steps == -1 and model.target_policy_noise == target_noise
    assert [m.out_features for m in model.actor.mu if hasattr(m, "out_features")] == [400, 300, 1]


def test_budgets_and_env_defaults():
    assert load("scale=paper").total_steps == 1_000_000
    assert load("scale=paper", "env=viscous").total_steps == 500_000
    v = load("env=viscous")
    assert (v.disturbance.name, v.memory) == ("two_pulses", 4)
    assert v.disturbance.eval == ["one_pulse", "two_pulses", "three_pulses"]
    w = load("disturbance=mixed")
    assert (w.disturbance.name, w.memory, w.disturbance.eval) == (
        "mixed",
        1,
        ["smooth", "impulsive"],
    )
    assert load("env=viscous", "memory=2").memory == 2


def test_cross_group_mismatches_are_rejected():
    with pytest.raises(ConfigError, match="belongs to env=viscous"):
        validate(load("env=wagner", "disturbance=two_pulses"))
    with pytest.raises(ConfigError, match="obs=full_wake is not available for env=viscous"):
        validate(load("env=viscous", "obs=full_wake"))
    with pytest.raises(ConfigError, match="designed for env=wagner"):
        validate(load("env=viscous", "agent=lqg"))


def test_slurm_launcher_config():
    with initialize_config_dir(config_dir=CONF_DIR, version_base="1.3"):
        cfg = compose("config", overrides=["launcher=slurm"], return_hydra_config=True)
    lc = cfg.hydra.launcher
    assert lc._target_.endswith("SlurmLauncher")
    assert lc.cpus_per_task == 1 and lc.max_num_timeout > 0 and lc.timeout_min > 0


def test_experiments_sweep_the_cells_of_their_figure():
    with initialize_config_dir(config_dir=CONF_DIR, version_base="1.3"):
        cfg = compose("config", overrides=["experiment=wagner_curves"], return_hydra_config=True)
    params = cfg.hydra.sweeper.params
    assert params.disturbance == "smooth,impulsive"
    assert params.obs == "no_wake,pressure,full_wake" and str(params.memory) == "1,2"
    b = load("experiment=wagner_boxplots")
    assert (b.obs.name, b.memory) == ("full_wake", 2)
    assert [f.disturbance for f in b.final_evals] == ["smooth", "impulsive"]
