"""lcagent from Python: the stacking env (Gymnasium's API), the VLM, the planner, trained
policies, learned skills,
the lifelong store and run metrics.

    import lcagent
    env = lcagent.StackEnv("Stack the red object on the blue object")
    obs, info = env.reset(seed=0)
    obs, reward, terminated, truncated, info = env.step(env.action_space.sample())

The work is done by the C++ library (the module lcagent._lcagent); this package adds the
Gymnasium-style surface. Gymnasium itself is not needed (it is not packaged by Debian 12): the
spaces here follow gymnasium.spaces.Box and Dict, and the env follows gymnasium.Env.
"""

from lcagent._lcagent import Error, all_captions, asset_dir, state_size
from lcagent import spaces
from lcagent.detector import Detector
from lcagent.env import StackEnv
from lcagent.planner import plan
from lcagent.policy import Policy
from lcagent.runs import metrics
from lcagent.skills import Skills, imitate
from lcagent.store import Store

__all__ = ["Detector", "Error", "Policy", "Skills", "StackEnv", "Store", "all_captions", "asset_dir", "imitate", "metrics", "plan", "spaces", "state_size"]
