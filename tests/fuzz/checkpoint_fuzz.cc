// Fuzz target: the files `--resume` reads before the tensors: checkpoints/LATEST through
// RunDirectory::LatestCheckpoint (core/run_directory.h) and the checkpoint's state.json through
// ReadJsonFile and ParseCheckpointState (agent/checkpoint_state.h). The input is split by
// FuzzedDataProvider: the run's goal count and reset schedule, LATEST's text, then state.json.
#include <fuzzer/FuzzedDataProvider.h>

#include <cstdint>
#include <filesystem>
#include <string>

#include <nlohmann/json.hpp>

#include "agent/checkpoint_state.h"
#include "core/files.h"
#include "core/run_directory.h"
#include "fuzz_common.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace lcagent;
  FuzzedDataProvider in(data, size);
  agent::CheckpointExpectation expect;
  expect.goals = in.ConsumeIntegralInRange<size_t>(1, 9);
  expect.reset_samples = in.ConsumeBool() ? in.ConsumeIntegralInRange<int64_t>(1, 5000) : 0;
  const std::string latest = in.ConsumeRandomLengthString(64);
  const std::string state = in.ConsumeRemainingBytesAsString();

  const std::string run = fuzz::ScratchDir() + "/run";
  std::filesystem::create_directories(run + "/checkpoints");
  const RunDirectory dir(run, RunKind{"run directory", "lcagent train"});
  fuzz::WriteFile(run + "/checkpoints/LATEST", reinterpret_cast<const uint8_t*>(latest.data()), latest.size());
  fuzz::Refusing([&] {
    const std::string ckpt = dir.LatestCheckpoint();
    // Whatever LATEST holds, the checkpoint it names lies inside the run's checkpoints/.
    const std::filesystem::path rel = std::filesystem::path(ckpt).lexically_relative(run + "/checkpoints");
    fuzz::Check(!rel.empty() && rel.begin()->string() != ".." && rel.has_filename() && rel.parent_path().empty(),
                "LATEST names a directory in checkpoints/");
  });
  const std::string path = fuzz::ScratchFile("state.json", reinterpret_cast<const uint8_t*>(state.data()), state.size());
  fuzz::Refusing([&] {
    const agent::CheckpointCounters c = agent::ParseCheckpointState(ReadJsonFile(path), expect, path);
    fuzz::Check(c.goal_episodes.size() == expect.goals, "one episode counter per goal");
    fuzz::Check(expect.reset_samples == 0 || c.next_reset >= 1, "a reset schedule that can advance");
  });
  return 0;
}
