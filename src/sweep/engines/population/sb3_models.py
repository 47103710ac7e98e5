"""Members as SB3 TD3 models: SB3's own initialisation in, standard TD3 zips out.

A member's initial networks are those of ``stable_baselines3.TD3(..., seed=seed)`` for its
cell (torch's default ``nn.Linear`` initialisation drawn after ``set_random_seed(seed)``,
the targets copies of the online networks), built by SB3 itself. A checkpoint writes the
member's weights, both Adam states (moments and step counts), ``num_timesteps`` and
``_n_updates`` into an SB3 TD3 object and saves it with ``TD3.save``, so ``TD3.load``
opens it and SB3 could go on training from it.

SB3 names: ``actor.mu.{0,2,4}``, ``critic.qf{j}.{0,2,4}`` (and ``*_target``); the layer
weights are (out, in), stored here transposed as (in, out).
"""

from __future__ import annotations

from typing import Any, cast

import torch

from sweep.engines.population.learner import Layers, PopulationTD3

LINEAR = (0, 2, 4)  # indices of the nn.Linear modules in SB3's create_mlp Sequential


def _names(net: str, q: int | None = None) -> list[tuple[str, str]]:
    prefix = f"{net}.mu" if q is None else f"{net}.qf{q}"
    return [(f"{prefix}.{i}.weight", f"{prefix}.{i}.bias") for i in LINEAR]


def _put(layers: Layers, row: int, sd: dict[str, torch.Tensor], names) -> None:
    with torch.no_grad():
        for (w, b), (wn, bn) in zip(layers, names, strict=True):
            w[row] = sd[wn].T.to(w)
            b[row, 0] = sd[bn].to(b)


def _get(layers: Layers, row: int, names, out: dict[str, torch.Tensor]) -> None:
    for (w, b), (wn, bn) in zip(layers, names, strict=True):
        out[wn] = w[row].detach().T.contiguous().cpu()
        out[bn] = b[row, 0].detach().cpu().clone()


def load_member(learner: PopulationTD3, p: int, policy_state: dict[str, torch.Tensor]) -> None:
    """Copy an SB3 TD3 policy's state dict into member p (online and target networks)."""
    P = learner.P
    _put(learner.actor, p, policy_state, _names("actor"))
    _put(learner.actor_target, p, policy_state, _names("actor_target"))
    for q in (0, 1):
        _put(learner.critic, q * P + p, policy_state, _names("critic", q))
        _put(learner.critic_target, q * P + p, policy_state, _names("critic_target", q))
    learner.refresh_targets()


def member_policy_state(learner: PopulationTD3, p: int) -> dict[str, torch.Tensor]:
    """Member p's networks as an SB3 TD3 policy state dict."""
    P = learner.P
    out: dict[str, torch.Tensor] = {}
    _get(learner.actor, p, _names("actor"), out)
    _get(learner.actor_target, p, _names("actor_target"), out)
    for q in (0, 1):
        _get(learner.critic, q * P + p, _names("critic", q), out)
        _get(learner.critic_target, q * P + p, _names("critic_target", q), out)
    return out


def _optimizer_state(opt, steps: int, moments, template_sd: dict[str, Any]) -> dict[str, Any]:
    """A torch Adam state dict from one member's stacked moments (param order = SB3's)."""
    state = {}
    if steps > 0:
        for i, (m, v) in enumerate(moments):
            state[i] = {"step": torch.tensor(float(steps)), "exp_avg": m, "exp_avg_sq": v}
    return {"state": state, "param_groups": template_sd["param_groups"]}


def _sb3_moments(learner: PopulationTD3, opt, p: int, critic: bool):
    """Member p's Adam moments in SB3's parameter order, shaped like nn.Linear tensors."""
    per = opt.member_state(p)  # one entry per stacked tensor: (t, m rows, v rows)
    steps = per[0][0]
    rows = (0, 1) if critic else (0,)
    out = []
    for r in rows:  # qf0 parameters, then qf1 (critic.parameters() order)
        for k, (_, m, v) in enumerate(per):
            fix = (lambda x: x.T.contiguous()) if k % 2 == 0 else (lambda x: x[0].clone())
            out.append((fix(m[r]), fix(v[r])))
    return steps, out


def save_member(model, learner: PopulationTD3, p: int, path, num_timesteps: int, seed: int) -> None:
    """Write member p into the SB3 TD3 ``model`` (same spaces and settings) and save it."""
    model.policy.load_state_dict(member_policy_state(learner, p))
    for name, critic in (("actor", False), ("critic", True)):
        opt = getattr(model, name).optimizer
        stacked = learner.critic_opt if critic else learner.actor_opt
        steps, moments = _sb3_moments(learner, stacked, p, critic)
        opt.load_state_dict(_optimizer_state(opt, steps, moments, opt.state_dict()))
    model.num_timesteps = int(num_timesteps)
    model._n_updates = int(learner.n_updates[p])
    model.seed = int(seed)
    model._last_obs = None
    model.save(path)


def restore_member(learner: PopulationTD3, p: int, path) -> dict[str, Any]:
    """Load member p from an SB3 TD3 zip (weights, Adam, counts); returns SB3's data dict."""
    from stable_baselines3.common.save_util import load_from_zip_file

    loaded, tensors, _ = load_from_zip_file(path, device="cpu")
    data: dict[str, Any] = loaded or {}
    params = cast(dict[str, Any], tensors)  # state dicts by name (SB3 types them loosely)
    load_member(learner, p, params["policy"])
    learner.n_updates[p] = int(data.get("_n_updates", 0))
    for name, critic in (("actor.optimizer", False), ("critic.optimizer", True)):
        st = params[name]["state"]
        stacked = learner.critic_opt if critic else learner.actor_opt
        n_t = len(stacked.params)
        if not st:
            continue
        step = int(float(st[0]["step"]))
        moments = []
        for k in range(n_t):
            rows_m, rows_v = [], []
            for r in (0, 1) if critic else (0,):
                e = st[r * n_t + k]
                m, v = e["exp_avg"], e["exp_avg_sq"]
                if k % 2 == 0:
                    m, v = m.T, v.T
                else:
                    m, v = m[None, :], v[None, :]
                rows_m.append(m)
                rows_v.append(v)
            moments.append((torch.stack(rows_m), torch.stack(rows_v)))
        stacked.set_member_state(p, step, moments)
    return data


def sb3_initial_policy(make_model, seed: int) -> dict[str, torch.Tensor]:
    """SB3's initial policy state dict for ``seed`` (``make_model(seed)`` builds the TD3)."""
    return {k: v.clone() for k, v in make_model(seed).policy.state_dict().items()}
