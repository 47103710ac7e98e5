"""SB3's off-policy schedule for one member (``OffPolicyAlgorithm.learn``), per member.

With ``train_freq=(1, "episode")`` SB3 alternates rollouts of one episode and training:

- a step's action is uniform random while ``num_timesteps < learning_starts`` (checked
  before the step), the noisy policy afterwards;
- after each step ``num_timesteps`` grows by one; the checkpoint callback fires when it is
  a multiple of ``eval_every`` or equals ``total``, and training stops at ``total``
  (the callback returns False before the step's transition is stored);
- after a complete episode of L steps, if ``num_timesteps > learning_starts``, ``train``
  runs ``gradient_steps`` updates (L when ``gradient_steps = -1``).

The population collects a member's whole episode with its weights fixed (they are fixed
during an SB3 rollout too), then owes the updates; ``log`` records (env step, updates)
exactly as SB3's ``train`` calls would.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np


def step_flags(t, eval_every, total):
    """(checkpoint now, stop now) after the step that made ``num_timesteps`` = t (ints or
    arrays): SB3's checkpoint callback fires at multiples of eval_every and at total, and
    returns False (stop) at total."""
    t = np.asarray(t)
    return (t % eval_every == 0) | (t == total), t >= total


@dataclass
class MemberSchedule:
    total: int
    learning_starts: int
    eval_every: int
    gradient_steps: int = -1
    num_timesteps: int = 0
    owed: int = 0  # updates due before the member's next action
    done: bool = False
    log: list[tuple[int, int]] = field(default_factory=list)

    def end_episode(self, length: int) -> int:
        """A complete rollout of ``length`` steps: the updates SB3 runs now."""
        t = self.num_timesteps
        if t > 0 and t > self.learning_starts:
            n = self.gradient_steps if self.gradient_steps >= 0 else length
            if n > 0:
                self.owed += n
                self.log.append((t, n))
        return self.owed

    def stop(self) -> None:
        self.done = True
        self.owed = 0
