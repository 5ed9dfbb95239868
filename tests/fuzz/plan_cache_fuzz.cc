// Fuzz target: the planner's plan cache file (JSON, reused across runs) through PlanCache's
// constructor (planner/plan_cache.h), which loads it. A cache that loads must answer lookups and
// store a plan.
#include <cstdint>

#include "fuzz_common.h"
#include "planner/plan_cache.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace lcagent;
  const std::string path = fuzz::ScratchFile("plans.json", data, size);
  return fuzz::Refusing([&] {
    PlanCache cache(path);
    cache.Find("template", "builtin", "Stack the red object on the blue object");
    PlanResult plan;
    plan.backend = "template";
    plan.model = "builtin";
    const size_t before = cache.size();
    fuzz::Must("a loaded cache stores a plan", [&] { cache.Store("template", "builtin", "Grasp the red object", plan); });
    fuzz::Check(cache.size() >= before, "storing keeps the loaded plans");
  });
}
