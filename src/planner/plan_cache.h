// Plan cache: one plan per (backend, model, instruction), so a training run asks a backend once.
// In memory, optionally mirrored to a JSON file that survives runs.
#pragma once

#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <tuple>

#include "planner/planner.h"

namespace lcagent {

// Thread-safe map (backend, model, instruction) -> PlanResult. With a path, the file is read at
// construction (a missing file is an empty cache) and rewritten atomically after every Store.
// File layout: {"format": "lcagent-plan-cache", "version": 1, "plans": [{"backend", "model",
// "instruction", "subgoals": [caption text...], "raw_text", "unmapped": [...]}]}.
class PlanCache {
 public:
  // An in-memory cache, or one backed by `path` (throws lcagent::Error if it exists but is corrupt).
  explicit PlanCache(std::string path = "");

  // The cached plan, if any. Instructions match after trimming and collapsing whitespace.
  std::optional<PlanResult> Find(const std::string& backend, const std::string& model,
                                 const std::string& instruction) const;

  // Stores a plan (replacing an older one) and rewrites the file when there is one.
  void Store(const std::string& backend, const std::string& model, const std::string& instruction,
             const PlanResult& plan);

  // Number of cached plans.
  size_t size() const;

  // The backing file ("" for memory only).
  const std::string& path() const { return path_; }

 private:
  struct Key {
    std::string backend, model, instruction;
    bool operator<(const Key& o) const {
      return std::tie(backend, model, instruction) < std::tie(o.backend, o.model, o.instruction);
    }
  };
  static Key MakeKey(const std::string& backend, const std::string& model,
                     const std::string& instruction);
  void Load();
  void SaveLocked() const;

  std::string path_;
  mutable std::mutex mu_;
  std::map<Key, PlanResult> plans_;
};

// A planner that answers from a PlanCache and asks the wrapped planner only on a miss.
class CachedPlanner : public Planner {
 public:
  // Wraps `inner`; `cache` may be shared by several planners and threads.
  CachedPlanner(std::unique_ptr<Planner> inner, std::shared_ptr<PlanCache> cache);

  // The cached plan, or the inner planner's (then stored). Failures are not cached.
  PlanResult Plan(const std::string& instruction) override;
  // The wrapped backend's name.
  std::string Backend() const override { return inner_->Backend(); }
  // The wrapped backend's model.
  std::string Model() const override { return inner_->Model(); }
  // Whether the last Plan() call was answered from the cache.
  bool last_was_hit() const { return last_hit_; }

 private:
  std::unique_ptr<Planner> inner_;
  std::shared_ptr<PlanCache> cache_;
  bool last_hit_ = false;
};

}  // namespace lcagent
