"""The lifelong store as a dataset: every stored episode as numpy arrays in robomimic's keys."""

import json

from lcagent import _lcagent
from lcagent.env import StackEnv


class Store:
    """A lifelong store directory (`lcagent train --store DIR`, `lcagent curriculum --store DIR`),
    opened read-only (safe while a run appends to it).

        store = lcagent.Store("out/store")
        for demo in store:                  # every episode of every shard, in order
            demo["actions"], demo["obs"]["state"], demo["rewards"], demo["attrs"]["task"]
        env = store.env()                   # the env the episodes were collected in

    A demo holds robomimic's keys: actions float32 [T, 2], rewards float32 [T], dones int64 [T],
    states float64 [T, P] (physics before each action), final_state [P], obs and next_obs dicts of
    state float32 [T, 15], captions uint8 [T, 9] (the annotator's truths, all_captions order) and,
    when the store keeps images, <camera>_image uint8 [T, H, W, 3]; attrs: num_samples, task, seed,
    run, episode, reward_step."""

    def __init__(self, dir):
        self._s = _lcagent.Store(str(dir))
        self.env_args = json.loads(self._s.env_args())

    @property
    def dir(self):
        return self._s.dir

    @property
    def shards(self):
        """Each shard's path, key, demos, samples, whether it holds images, and why it cannot be read
        ("" when it can)."""
        return self._s.shards()

    def demos(self, shard=None, images=False):
        """The demos of one shard (its index in the listing `shards` last gave, or the one made when
        the store was opened), or of every readable shard in order (listed afresh)."""
        if shard is not None:
            yield from self._s.demos(int(shard), bool(images))
            return
        for k, info in enumerate(self.shards):
            if not info["error"]:
                yield from self._s.demos(k, bool(images))

    def __iter__(self):
        return self.demos()

    def env(self, task="Stack the red object on the blue object", **kwargs):
        """A StackEnv with the settings the episodes were collected with."""
        return StackEnv.from_env_args(self.env_args, task, **kwargs)

    def __repr__(self):
        shards = self.shards
        return f"Store({self.dir!r}: {len(shards)} shards, {sum(s['demos'] for s in shards)} demos)"
