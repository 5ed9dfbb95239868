"""A trained policy: the language-conditioned Transformer of a task run, acting on states."""

import numpy as np

from lcagent import _lcagent


class Policy:
    """The newest checkpoint of a task run (`lcagent train --out RUN`), opened read-only (safe while
    the run trains).

        policy = lcagent.Policy.load("runs/stack")
        env = lcagent.StackEnv(policy.task, cameras=False)
        obs, _ = env.reset(seed=0)
        obs, reward, terminated, truncated, info = env.step(policy.act(obs))
    """

    def __init__(self, run_dir=""):
        """run_dir "" (the default): the shipped stack policy (assets/models/policy_stack)."""
        self._p = _lcagent.Policy(str(run_dir))
        self._rng = np.random.default_rng()

    @classmethod
    def load(cls, run_dir=""):
        return cls(run_dir)

    @property
    def task(self):
        """The run's task as text."""
        return self._p.task

    @property
    def subgoals(self):
        """The plan's sub-goal captions the run was rewarded for."""
        return self._p.subgoals

    @property
    def goal(self):
        """The run's goal vector (float32): the normalised mean of its sub-goals' VLM embeddings."""
        return self._p.goal

    @property
    def grid(self):
        """K of the K x K action grid; an action is the centre of a cell."""
        return self._p.grid

    @property
    def round(self):
        return self._p.round

    def act(self, state, goal=None, *, greedy=True, temperature=1.0, epsilon=0.0, seed=None):
        """The (x, y) action, float32 [2], for a state vector float32 [15] (or an observation dict
        holding one). goal: another goal vector of the same size (default: the run's). greedy: the
        most likely cell (evaluation); otherwise sampled with `temperature` and a share `epsilon`
        of uniform cells, from `seed` (default: drawn from this policy's generator)."""
        if isinstance(state, dict):
            state = state["state"]
        goal = np.zeros(0, np.float32) if goal is None else goal
        if seed is None:
            seed = int(self._rng.integers(0, 2**63))
        return self._p.act(np.asarray(state), np.asarray(goal), bool(greedy), float(temperature), float(epsilon),
                           int(seed))

    def __repr__(self):
        return f"Policy({self.task!r}, round {self.round})"
