"""StackEnv: the basket with three cubes and a suction tool, in the shape of gymnasium.Env."""

import itertools
import json

import numpy as np

from lcagent import _lcagent, spaces

# Each env renders on the next of the machine's EGL displays (Mesa rasterises one frame at a time
# per display, so envs stepped on parallel threads scale only on different ones).
_render_slots = itertools.count()


class StackEnv:
    """The stacking env with Gymnasium's API: reset(seed=, options=) -> (obs, info) and
    step(action) -> (obs, reward, terminated, truncated, info).

    An action is an (x, y) point of the workspace in metres: with the gripper empty a pick of the
    topmost object there, holding one a place there. The observation is a dict of the state vector
    ("state", float32 [15]: the three object positions, the tool position, the held object
    one-hot) and, with `cameras`, the two views ("front_left", "front_right", uint8 [H, W, 3]).
    The reward is sparse: 1 on the step that solves the task. `terminated`: the task is solved;
    `truncated`: the step limit (`horizon`) is reached. `info` holds the task as text and the
    annotator's captions of the state (what is true in the scene, in the VLM's wording).

    One env is used from one thread at a time; several envs may step on several threads (the GIL
    is released while an env steps or renders).
    """

    metadata = {"render_modes": ["rgb_array"], "render_fps": 2}

    def __init__(self, task="Stack the red object on the blue object", *, cameras=True, render_mode=None,
                 width=128, height=128, horizon=10, _env_kwargs=None):
        if render_mode not in (None, "rgb_array"):
            raise ValueError(f"render_mode must be None or 'rgb_array', not {render_mode!r}")
        for name, value in (("width", width), ("height", height), ("horizon", horizon)):
            if not isinstance(value, (int, np.integer)) or value <= 0:
                raise ValueError(f"{name} must be a positive integer, not {value!r}")
        self.render_mode = render_mode
        renderer = bool(cameras) or render_mode == "rgb_array"
        self._env = _lcagent.Env(str(task), renderer, bool(cameras), int(width), int(height), int(horizon),
                                 next(_render_slots) if renderer else 0,
                                 "" if _env_kwargs is None else json.dumps(_env_kwargs))
        width, height = (self._env.width, self._env.height) if renderer else (width, height)
        half = self._env.workspace_half
        self._half32 = float(np.float32(half))
        self.action_space = spaces.Box(-half, half, shape=(2,), dtype=np.float32)
        observations = {"state": spaces.Box(-np.inf, np.inf, shape=(_lcagent.state_size,), dtype=np.float32)}
        if cameras:
            for camera in self._env.cameras:
                observations[camera] = spaces.Box(0, 255, shape=(height, width, 3), dtype=np.uint8)
        self.observation_space = spaces.Dict(observations)
        self.spec = None
        self._np_random = None
        self._needs_reset = True

    @classmethod
    def from_env_args(cls, env_args, task="Stack the red object on the blue object", **kwargs):
        """The env a lifelong store's episodes were collected in (robomimic's env_args, as
        Store.env_args gives it): the same scene settings, step limit and camera size."""
        if not isinstance(env_args, dict) or not isinstance(env_args.get("env_kwargs"), dict):
            raise ValueError("env_args must be a dict with an env_kwargs dict (Store(...).env_args)")
        return cls(task, _env_kwargs=env_args["env_kwargs"], **kwargs)

    # Gymnasium's seeding: reset(seed=s) re-seeds the env's generator; reset() goes on drawing from it.
    @property
    def np_random(self):
        if self._np_random is None:
            self._np_random = np.random.default_rng()
        return self._np_random

    @np_random.setter
    def np_random(self, value):
        self._np_random = value

    @property
    def unwrapped(self):
        return self

    @property
    def task(self):
        """The task as text, e.g. 'Stack the red object on the blue object'."""
        return self._env.task

    @property
    def horizon(self):
        return self._env.horizon

    def reset(self, *, seed=None, options=None):
        """Starts an episode. options: {"task": "..."} changes the task first; {"episode_seed": s}
        starts exactly the episode of lcagent's reset seed s (a stored demo's attrs["seed"]: its
        actions then replay it) instead of one drawn from the env's generator."""
        if seed is not None:
            self._np_random = np.random.default_rng(seed)
        options = options or {}
        unknown = set(options) - {"task", "episode_seed"}
        if unknown:
            raise ValueError(f"unknown reset option(s) {sorted(unknown)}; the options are 'task' and 'episode_seed'")
        if "task" in options:
            self._env.set_task(str(options["task"]))
        if "episode_seed" in options:
            episode_seed = int(options["episode_seed"])
            if not 0 <= episode_seed < 2**64:
                raise ValueError(f"episode_seed must be an integer in [0, 2**64), not {options['episode_seed']!r}")
        else:
            episode_seed = int(self.np_random.integers(0, 2**63))
        obs = self._env.reset(episode_seed)
        self._needs_reset = False
        return obs, {"task": self._env.task, "captions": self._env.captions(), "episode_seed": episode_seed}

    def step(self, action):
        if self._needs_reset:
            raise RuntimeError("call reset() before step(), and again after an episode ends")
        x, y = self._point(action)
        obs, reward, solved, done, primitive, physics_steps = self._env.step(x, y)
        self._needs_reset = done
        info = {"task": self._env.task, "captions": self._env.captions(), "primitive": primitive,
                "physics_steps": physics_steps}
        return obs, float(reward), bool(solved), bool(done and not solved), info

    def render(self):
        """Both camera views side by side, uint8 [H, 2W, 3]."""
        return self._env.frame()

    def close(self):
        self._env = None

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()
        return False

    def _point(self, action):
        a = np.asarray(action)
        if not (np.issubdtype(a.dtype, np.integer) or np.issubdtype(a.dtype, np.floating) or a.dtype == np.bool_):
            raise TypeError(f"action must be real numbers (x, y) in metres, got dtype {a.dtype}")
        if a.shape != (2,):
            raise ValueError(f"action must have shape (2,): one (x, y) point in metres, got shape {a.shape}")
        x, y = (float(v) for v in a)
        half = self._env.workspace_half
        for name, v in (("x", x), ("y", y)):
            if not np.isfinite(v) or abs(v) > self._half32:
                raise ValueError(f"action {name} = {v} lies outside the workspace [-{half}, {half}] m")
        # A float32 bound rounds above the workspace's edge: such a point is the edge.
        return float(np.clip(x, -half, half)), float(np.clip(y, -half, half))

    def __repr__(self):
        return f"StackEnv({self.task!r})"
