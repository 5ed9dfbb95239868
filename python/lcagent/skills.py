"""Learned skills and the scheduler: a new command carried out as a sequence of skills."""

import json

from lcagent import _lcagent


class Skills:
    """A trained skills directory (`lcagent train-skills --out DIR`) with the VLM it was trained
    with (or `vlm`, which must hold the same weights).

        skills = lcagent.Skills("out/skills0")
        result = skills.run("Stack all three objects", episodes=10, recover=True)
        result["success"], result["failures"]
    """

    def __init__(self, dir, vlm=""):
        self._s = _lcagent.Skills(str(dir), str(vlm))

    @property
    def skills(self):
        """The captions the directory learned, in goal order."""
        return self._s.skills

    @property
    def dir(self):
        return self._s.dir

    @property
    def round(self):
        """The training round of the policy."""
        return self._s.round

    def run(self, command, *, episodes=1, seed=7000001, first_episode=0, recover=False, skill_steps=5, retries=3,
            planner="template", steps=False):
        """Runs `episodes` scheduled episodes of `command` (as `lcagent run --json`): episode k starts
        from the reset seed of (seed, first_episode + k). recover=True is the closed-loop scheduler.
        Returns a dict: command, plan, success, failures, episodes (with steps=True every step's
        skill, VLM scores, annotator truth and events)."""
        if not isinstance(command, str):
            raise TypeError(f"command must be a str, not {type(command).__name__}")
        text = self._s.run(command, int(episodes), int(seed), int(first_episode), bool(recover), int(skill_steps),
                           int(retries), str(planner), bool(steps))
        return json.loads(text)

    def __repr__(self):
        return f"Skills({self.dir!r}: {len(self.skills)} skills, round {self.round})"
