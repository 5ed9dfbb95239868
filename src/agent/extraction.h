// Extract and Transfer (paper, section 5.2): what the lifelong store holds, read for a new task.
//
// At the start of a task, every stored episode, whatever task it was collected for, is scored
// against the new task's sub-goals and checked with the new task's own env predicate; each
// sub-goal first detected at o_t (and the task's success first at o_t) makes the prefix up to t
// a sample of the new task buffer, conditioned on the new task. The relabeling is InferRewards,
// the function the online Infer phase calls (infer_rewards.h): one code path for both.
//
// Where the image embeddings come from, cheapest first: the store's cache when the VLM weights'
// SHA-256 matches the one it was made with; else the stored camera images, re-embedded; else
// the stored physics states, re-rendered and re-embedded. What is re-embedded is cached back as a
// sidecar (when the store is open for append), so the next task reads it from the cache. A cache
// of other weights is never used.
//
// Also here: the conversions between the agent's Episode and the store's StoredEpisode.
#pragma once

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "agent/episode.h"
#include "agent/infer_rewards.h"
#include "env/renderer.h"
#include "env/stack_env.h"
#include "policy/action_grid.h"
#include "store/lifelong_store.h"

namespace lcagent::vlm {
class Detector;
}

namespace lcagent::agent {

// The store's meta for episodes of this env, renderer and scene (physics_size: StackEnv::PhysicsStateSize);
// with `images`, every episode carries both cameras' pixels (a store holds images always or never).
store::StoreMeta StoreMetaFor(const StackEnvConfig& env, const RenderConfig& render, int physics_size, bool images);

// An episode as the store keeps it (actions as the cell centres of `grid`). Needs the episode's
// physics states (a collect request with record_physics); throws lcagent::Error otherwise.
store::StoredEpisode ToStoredEpisode(const Episode& e, const std::string& task, const std::string& run,
                                     const policy::ActionGrid& grid);

// A stored episode as the agent's Episode: states, annotator truth, physics, images, embeddings as
// stored, actions as cells of `grid` (the cell holding each stored point). reward_step is left 0:
// it belongs to the task the episode is read for (SolvedStep).
Episode FromStoredEpisode(const store::StoredEpisode& s, const policy::ActionGrid& grid);

// The first t in 1..T at which `task` holds in the stored physics state of o_t (0: never), read
// by putting `env` into each state: the env's own success predicate.
int SolvedStep(const Episode& e, const Task& task, StackEnv& env);

// How embeddings were obtained, and what the extraction found.
struct ExtractionStats {
  int64_t shards = 0, episodes = 0, observations = 0;
  int64_t unreadable_shards = 0;  // listed with an error (truncated, corrupt): skipped; `lcagent store verify` tells more
  int64_t from_cache = 0, re_embedded = 0, re_rendered = 0;  // observations, by embedding source
  int64_t prefixes = 0, samples = 0, env_rewards = 0, subgoal_rewards = 0;
  double read_s = 0, embed_s = 0, predicate_s = 0, relabel_s = 0, total_s = 0;
  nlohmann::json ToJson() const;
};

// What extraction needs besides the store and the task.
struct ExtractionContext {
  const vlm::Detector* detector = nullptr;  // needed only for VLM rewards
  std::string vlm_sha256;                   // of the detector's weights (matches the cache or not)
  StackEnv* env = nullptr;                  // for the predicate and re-rendering (its scene = the store's)
  RenderConfig render;                      // camera setup (re-rendering)
  policy::ActionGrid grid{32, 0.17};
  bool write_cache = false;                 // cache re-embedded observations back (store open for append)
};

// Called once per shard with its episodes (relabelled for the new task: reward_step set) and the
// InferRewards outcome over them: the run adds outcome.prefixes to its buffer exactly as after a round.
using ExtractedShard = std::function<void(const std::vector<Episode>& episodes, const InferOutcome& outcome)>;

// Runs the extraction over every complete shard of `store`. Throws lcagent::Error naming the shard
// when one cannot be read or re-rendered (a scene of another size: the store's meta says which).
ExtractionStats ExtractFromStore(store::LifelongStore& store, const Task& task, const SubgoalSet& subgoals,
                                 const InferSettings& settings, const ExtractionContext& ctx,
                                 const ExtractedShard& on_shard);

}  // namespace lcagent::agent
