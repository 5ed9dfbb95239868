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

    def __init__(self, dir="", vlm=""):
        """dir "" (the default): the shipped skills (assets/models/skills)."""
        self._s = _lcagent.Skills(str(dir), str(vlm))

    @classmethod
    def load(cls, dir="", vlm=""):
        return cls(dir, vlm)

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

    def imitate(self, video, *, episodes=1, seed=9000001, recover=True, k=3, gamma=None, frames=False):
        """Reads a demonstration video (a path) with the skills' VLM and reproduces it `episodes`
        times from new starts (as `lcagent imitate --json`): the sub-goal sequence read, the task it
        implies, and each reproduction's outcome and whether its final towers match the video's.
        k: frames a caption must hold to count; gamma: the VLM threshold (None: the model's);
        frames=True adds every frame's scores."""
        text = self._s.imitate(str(video), int(episodes), int(seed), bool(recover), int(k),
                               -2.0 if gamma is None else float(gamma), bool(frames))
        return json.loads(text)

    def __repr__(self):
        return f"Skills({self.dir!r}: {len(self.skills)} skills, round {self.round})"


def imitate(video, skills, **kwargs):
    """Skills(skills).imitate(video, **kwargs): imitation of a demonstration video by learned skills."""
    return (skills if isinstance(skills, Skills) else Skills(skills)).imitate(video, **kwargs)
