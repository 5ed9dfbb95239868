// `lcagent bench store`: how fast the lifelong store is read back for a new task, per embedding
// source (the cache, stored images, re-rendered states), and what a stored step costs on disk.
//
// It builds its stores once in `dir` (kept, so a second run measures without collecting again):
// uniform-random episodes of Triple Stack (the longest episodes), collected by the agent's own
// collector with the embedded VLM, physics states always, images in a second, smaller store.
#pragma once

#include <cstdint>
#include <functional>
#include <string>

#include <nlohmann/json.hpp>

namespace lcagent::agent {

struct StoreBenchConfig {
  std::string dir;                     // where the bench stores live (created, then reused)
  int64_t observations = 100000;       // of the store without images (the cache measurement)
  int64_t image_observations = 5000;   // of the store with images (re-embedding, bytes per step)
  int64_t render_observations = 1000;  // re-rendered from physics states (a slice of the first store)
  int actors = 2;
  uint64_t seed = 0;
  std::string vlm_dir;                 // "" = the embedded default
};

// Runs the measurements; `progress` gets one line per phase. Returns the figures as JSON.
nlohmann::json RunStoreBench(const StoreBenchConfig& config, const std::function<void(const std::string&)>& progress);

}  // namespace lcagent::agent
