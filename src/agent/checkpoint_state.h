// The counters of a run's checkpoint (checkpoints/round_NNNNNN/state.json) that a resumed run
// continues from, read back with every field checked. The file is outside input: a damaged or
// crafted run directory must give an lcagent::Error naming the file and the field, not a JSON
// library exception, and no counter that would make the loop misbehave (a next_reset of 0 with
// re-initialisations on never grows, so the loop that advances it would spin for ever).
#pragma once

#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include <nlohmann/json_fwd.hpp>

namespace lcagent::agent {

// What RoundLoop::Restore takes from state.json (the other keys are for people reading it).
struct CheckpointCounters {
  int round = 0;                         // the round the checkpoint closed
  std::vector<int64_t> goal_episodes;    // training episodes collected per goal (its stream's counter)
  int64_t next_reset = 0;                // buffer size of the next re-initialisation
  int resets = 0;                        // re-initialisations so far
  std::map<std::string, int64_t> rewards_per_subgoal;  // sub-goal rewards given so far, by caption
};

// What the run that resumes expects of its checkpoint.
struct CheckpointExpectation {
  size_t goals = 1;           // the config's goal count: goal_episodes must have one counter each
  int64_t reset_samples = 0;  // the first re-initialisation (0: none); the default of next_reset
};

// Reads state.json's counters (`state` as parsed; `source` names the file in errors). Accepts the
// older forms: "skill_episodes" for "goal_episodes", a task run's single "episodes" count, no
// "next_reset" / "resets" / "rewards_per_subgoal". Throws lcagent::Error naming `source` and the
// key when a field is missing, of the wrong type, negative, or disagrees with `expect`.
CheckpointCounters ParseCheckpointState(const nlohmann::json& state, const CheckpointExpectation& expect,
                                        const std::string& source);

}  // namespace lcagent::agent
