// Writes the fuzz targets' seed corpora: for each target, small valid inputs made by the
// project's own writers (safetensors, HDF5 datasets, store shards and sidecars, MP4 videos,
// episode messages, configs, metrics rows, plan caches) and a few malformed variants of them
// (truncated, a count that disagrees, a value out of range). tests/fuzz/make_corpus.sh runs it:
//   fuzz_seed_writer OUT_DIR     -> OUT_DIR/<target>/<seed>
#include <unistd.h>

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <sstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>
#include <toml++/toml.h>

#include "agent/agent_config.h"
#include "agent/episode.h"
#include "agent/mpi_messages.h"
#include "agent/round_metrics.h"
#include "core/caption.h"
#include "core/config_toml.h"
#include "core/error.h"
#include "core/files.h"
#include "io/hdf5_file.h"
#include "io/safetensors.h"
#include "io/video_writer.h"
#include "planner/plan_cache.h"
#include "planner/planner_registry.h"
#include "policy/policy_config.h"
#include "skills/skills.h"
#include "store/lifelong_store.h"
#include "store_fixture.h"
#include "vlm/clip_config.h"
#include "vlm/vlm_dataset.h"

namespace fs = std::filesystem;
using namespace lcagent;

namespace {

std::string g_out;

std::vector<uint8_t> ReadBytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::vector<uint8_t>((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

void Seed(const std::string& target, const std::string& name, const std::vector<uint8_t>& bytes) {
  const fs::path dir = fs::path(g_out) / target;
  fs::create_directories(dir);
  std::ofstream out(dir / name, std::ios::binary | std::ios::trunc);
  out.write(reinterpret_cast<const char*>(bytes.data()), static_cast<std::streamsize>(bytes.size()));
  if (!out) throw Error("cannot write seed " + (dir / name).string());
}

void Seed(const std::string& target, const std::string& name, const std::string& text) {
  Seed(target, name, std::vector<uint8_t>(text.begin(), text.end()));
}

// An HDF5 target's input in raw mode: an even first byte, then the file (hdf5_recipe.h).
std::vector<uint8_t> RawHdf5(std::vector<uint8_t> file) {
  file.insert(file.begin(), 0);
  return file;
}

// An HDF5 target's input in recipe mode: an odd first byte, then the edits' bytes.
std::vector<uint8_t> Recipe(const std::string& bytes) {
  std::vector<uint8_t> v = {1};
  v.insert(v.end(), bytes.begin(), bytes.end());
  return v;
}

// The first `keep` of `bytes` (a truncated file).
std::vector<uint8_t> Cut(std::vector<uint8_t> bytes, size_t keep) {
  bytes.resize(std::min(keep, bytes.size()));
  return bytes;
}

// ---- safetensors ----

std::vector<uint8_t> Safetensors(const std::vector<std::pair<std::string, std::vector<float>>>& floats,
                                 const std::vector<std::vector<int64_t>>& shapes,
                                 const std::map<std::string, std::string>& meta = {}) {
  std::vector<TensorToWrite> rows;
  for (size_t i = 0; i < floats.size(); ++i) {
    rows.push_back({floats[i].first, TensorDtype::kF32, shapes[i], floats[i].second.data(), floats[i].second.size() * 4});
  }
  return SerializeSafetensors(rows, meta);
}

void SafetensorsSeeds() {
  const std::vector<float> w = {0.5f, -1, 2, 0.25f, 3, -0.5f}, b = {1, -1};
  Seed("safetensors", "two_tensors_and_metadata", Safetensors({{"fc.weight", w}, {"fc.bias", b}}, {{2, 3}, {2}}, {{"format", "pt"}}));
  const int64_t ids[3] = {7, 8, 9};
  const uint8_t flags[2] = {1, 0};
  const float scalar = 4.0f;
  Seed("safetensors", "int_bool_scalar",
       SerializeSafetensors({{"ids", TensorDtype::kI64, {3}, ids, sizeof ids},
                             {"mask", TensorDtype::kBool, {2}, flags, sizeof flags},
                             {"scale", TensorDtype::kF32, {}, &scalar, 4},
                             {"empty", TensorDtype::kF16, {0, 4}, nullptr, 0}}));
  std::vector<uint8_t> huge = Safetensors({{"x", b}}, {{2}});
  for (int i = 0; i < 8; ++i) huge[i] = i == 7 ? 0x80 : 0;  // header length 2^63
  Seed("safetensors", "header_length_2_pow_63", huge);
  Seed("safetensors", "truncated", Cut(Safetensors({{"fc.weight", w}}, {{2, 3}}), 40));
  const std::string claim = R"({"x":{"dtype":"F32","shape":[1000000,1000000],"data_offsets":[0,4000000000000]}})";
  std::vector<uint8_t> big(8, 0);
  big[0] = static_cast<uint8_t>(claim.size());
  big.insert(big.end(), claim.begin(), claim.end());
  Seed("safetensors", "claims_10_pow_12_elements", big);
}

void StateDictSeeds() {
  // The fuzz target's SmallNet: fc.weight [2, 3], fc.bias [2], logit_scale [], ids [4] int64.
  const std::vector<float> w = {0.5f, -1, 2, 0.25f, 3, -0.5f}, b = {1, -1};
  const float scale = 2.0f, nan = std::numeric_limits<float>::quiet_NaN();
  const int64_t ids[4] = {0, 1, 2, 3};
  auto file = [&](const float* weight, const int64_t* shape_w) {
    return SerializeSafetensors({{"fc.weight", TensorDtype::kF32, {shape_w[0], shape_w[1]}, weight, 24},
                                 {"fc.bias", TensorDtype::kF32, {2}, b.data(), 8},
                                 {"logit_scale", TensorDtype::kF32, {}, &scale, 4},
                                 {"ids", TensorDtype::kI64, {4}, ids, sizeof ids}});
  };
  const int64_t right[2] = {2, 3}, wrong[2] = {3, 2};
  Seed("state_dict", "small_net", file(w.data(), right));
  std::vector<float> bad = w;
  bad[4] = nan;
  Seed("state_dict", "small_net_with_nan", file(bad.data(), right));
  Seed("state_dict", "small_net_wrong_shape", file(w.data(), wrong));
}

// ---- text inputs ----

void TextSeeds() {
  int i = 0;
  for (const char* t : {"Stack the red object on the blue object", "Grasp the green object.", "Stack all three objects",
                        "Stack the red object on the blue object and then the green object on the red object",
                        "please pick up the red block and put it on the blue one",
                        "build a tower of all three blocks", "grab the blue cube, then set it atop the green one",
                        "Stack the red object on the red object", "put the red object under the blue object", ""}) {
    Seed("task_text", "instruction_" + std::to_string(i++), std::string(t));
  }
  i = 0;
  for (const char* t : {"The robot is grasping the red object, The red object is on top of the blue object.",
                        "1. The robot is grasping the red object\n2. The red object is on top of the blue object\n",
                        "Sub-goals:\n- grasp the green object\n- the green object is on top of the red object",
                        "[\"The robot is grasping the blue object\", \"The blue object is on top of the green object\"]",
                        "Step 1: pick up red. Step 2: put it on blue. Then dance.", "nothing useful here"}) {
    Seed("plan_parser", "plan_" + std::to_string(i++), std::string(t));
  }
  const std::string completion = R"({"choices":[{"text":" The robot is grasping the red object, The red object is on top of the blue object."}]})";
  const std::string chat = R"({"choices":[{"message":{"role":"assistant","content":"The robot is grasping the red object"}}]})";
  Seed("http_reply", "completion", std::string("\x00", 1) + completion);
  Seed("http_reply", "chat", "\x01" + chat);
  Seed("http_reply", "error_object", std::string("\x00", 1) + R"({"error":{"message":"model not found sk-fuzz-secret-key"}})");
  Seed("http_reply", "not_json", "\x01<html>502 Bad Gateway</html>");
}

void PlanCacheSeeds() {
  const std::string path = (fs::temp_directory_path() / ("seed_plans_" + std::to_string(::getpid()) + ".json")).string();
  fs::remove(path);
  {
    PlanCache cache(path);
    PlanResult r;
    r.backend = "template";
    r.model = "builtin";
    r.subgoals = {ParseCaption("The robot is grasping the red object"), ParseCaption("The red object is on top of the blue object")};
    r.raw_text = "The robot is grasping the red object, The red object is on top of the blue object.";
    cache.Store("template", "builtin", "Stack the red object on the blue object", r);
    r.subgoals.resize(1);
    r.unmapped = {"dance (no caption)"};
    cache.Store("http", "llama@http://127.0.0.1:8080/v1/completions", "Grasp the red object", r);
  }
  Seed("plan_cache", "two_plans", ReadBytes(path));
  Seed("plan_cache", "wrong_version", R"({"format":"lcagent-plan-cache","version":"1","plans":[]})");
  fs::remove(path);
}

// ---- configs ----

void ConfigSeeds() {
  Seed("config_json", "agent_config", agent::AgentConfigToJson(agent::AgentConfig{}).dump(2));
  Seed("config_json", "skills_config", skills::SkillsConfigToJson(skills::DefaultSkillsConfig()).dump(2));
  Seed("config_json", "policy_config", policy::PolicyConfigToJson(policy::PolicyConfig{}).dump(2));
  Seed("config_json", "clip_config", ReadBytes(std::string(LCAGENT_FIXTURE_DIR) + "/clip/config.json"));
  Seed("config_json", "legacy_and_wrong_types",
       R"({"task":"Grasp the red object","planner":{"model_dir":"x","max_new_tokens":1.5},"env":{"horizon":-3}})");
  PlannerOptions options;
  options.backend = "http";
  options.url = "http://127.0.0.1:8080/v1";
  toml::table root;
  root.insert("planner", FieldsToToml(options));
  std::ostringstream text;
  text << root;
  Seed("config_toml", "planner_http", text.str());
  Seed("config_toml", "legacy_key_and_float", "[planner]\nmodel_dir = \"t5\"\nmax_new_tokens = 64.0\n");
  Seed("config_toml", "other_table", "[train]\nsteps = 3\n[planner]\nbackend = 'template'\n");
}

// ---- what --resume reads ----

void MetricsSeeds() {
  for (const bool skills : {false, true}) {
    agent::MetricsColumns columns;
    if (skills) columns.goal_slugs = {"grasp_red", "red_on_blue"};
    std::string text = agent::MetricsCsvHeader(columns) + "\n";
    for (int r = 0; r <= 3; ++r) {
      agent::RoundMetrics m;
      m.round = r;
      m.env_steps = 100 * r;
      m.episodes = 10 * r;
      m.eval_success = 0.25 * r;
      m.bc_loss = r ? 1.0 / r : std::nan("");
      m.success.assign(columns.goal_slugs.size(), 0.5);
      text += agent::MetricsCsvRow(m, columns) + "\n";
    }
    const char flag = static_cast<char>(2 | (skills ? 8 : 0));  // the checkpoint's round 2
    Seed("metrics_csv", skills ? "skill_run" : "task_run", std::string(1, flag) + text);
    Seed("metrics_csv", skills ? "skill_run_cut" : "task_run_cut", std::string(1, flag) + text.substr(0, text.size() - 9));
  }
}

// A checkpoint input as the target's FuzzedDataProvider splits it: LATEST's text (a backslash
// and another character end it), state.json, then the integers, read from the end.
std::string CheckpointInput(const std::string& latest, const std::string& state, uint8_t goals, bool resets) {
  std::string s = latest + "\\;" + state;
  if (resets) s += std::string("\x10\x00", 2);  // reset_samples, read after the bool
  s += static_cast<char>(resets ? 1 : 0);
  s += static_cast<char>(goals - 1);  // goals in 1..9, the first integer read
  return s;
}

void CheckpointSeeds() {
  const nlohmann::json state = {{"round", 3}, {"env_steps", 300}, {"episodes", 30}, {"goal_episodes", {30}},
                                {"next_reset", 0}, {"resets", 0}, {"rewards_per_subgoal", {{"The robot is grasping the red object", 4}}}};
  Seed("checkpoint", "task_run", CheckpointInput("round_000003", state.dump(2), 1, false));
  nlohmann::json skill = state;
  skill["goal_episodes"] = {10, 12, 8};
  skill["next_reset"] = 1500;
  skill["resets"] = 1;
  Seed("checkpoint", "skill_run", CheckpointInput("round_000003", skill.dump(2), 3, true));
  Seed("checkpoint", "older_task_run", CheckpointInput("round_000001", R"({"round":1,"episodes":12})", 1, false));
  Seed("checkpoint", "latest_escapes", CheckpointInput("../../..", R"({"round":-1,"goal_episodes":[1.5]})", 2, true));
}

// ---- MPI messages ----

void EpisodeSeeds() {
  std::vector<agent::Episode> episodes(2);
  for (int i = 0; i < 2; ++i) {
    agent::Episode& e = episodes[i];
    e.index = 40 + i;
    e.reset_seed = 1234567 + i;
    const int actions = 2 + i;
    e.cells.assign(actions, 17);
    e.states.assign(actions + 1, {});
    e.truth.assign(actions + 1, {});
    e.reward_step = i ? actions : 0;
    e.embed_dim = i ? 4 : 0;
    e.embeddings.assign(i ? (actions + 1) * 4 : 0, 0.5f);
    e.physics_size = 3;
    e.physics.assign((actions + 1) * 3, 0.25);
  }
  const std::vector<uint8_t> bytes = agent::SerializeEpisodes(episodes);
  Seed("episode_message", "two_episodes", bytes);
  Seed("episode_message", "one_empty_list", agent::SerializeEpisodes({}));
  Seed("episode_message", "truncated", Cut(bytes, bytes.size() / 2));

  // MPI collect requests (byte 0 even) and stats (odd).
  agent::CollectRequest q;
  q.task = SequenceTask({{Color::kRed, Color::kBlue}, {Color::kGreen, Color::kRed}});
  q.goal = {0.25f, -1.5f, 3.0f};
  q.episodes = 8;
  q.first_episode = 16;
  std::vector<uint8_t> request = agent::SerializeCollectRequest(q);
  request.insert(request.begin(), 0);
  Seed("mpi_request", "request", request);
  Seed("mpi_request", "request_truncated", Cut(request, request.size() / 2));
  agent::CollectStats st;
  st.env_steps = 80;
  st.wall_s = 1.5;
  st.frames_embedded = 88;
  std::vector<uint8_t> stats = agent::SerializeCollectStats(st);
  stats.insert(stats.begin(), 1);
  Seed("mpi_request", "stats", stats);
}

// ---- command configs (cli/config_file.h) ----

void CommandConfigSeeds() {
  Seed("command_config", "train", ReadBytes(std::string(LCAGENT_FIXTURE_DIR) + "/../../configs/train.toml"));
  Seed("command_config", "kinds",
       "command = \"Stack all three objects\"\nsteps = 300\nlr = 1e-3\nseed = 18446744073709551615\n"
       "task = \"a \\\"quoted\\\" \\u0001 task\"\nmirror = true\nasync_bc = false\ntags = [\"a\", 2, 3.5, true]\n");
  Seed("command_config", "refused", "out = \"x\"\n[t]\nk = 1\n");
}

// ---- HDF5 data ----

std::string TempPath(const std::string& name) {
  return (fs::temp_directory_path() / ("seed_" + std::to_string(::getpid()) + "_" + name)).string();
}

void VlmDatasetSeeds() {
  const std::vector<std::string> captions = AllCaptionTexts();
  for (const bool states : {false, true}) {
    const std::string path = TempPath(states ? "with_states.h5" : "plain.h5");
    {
      vlm::VlmDatasetWriter w(path, captions, 1, 4, 4, {{"seed", std::int64_t{7}}}, states ? 3 : 0);
      std::vector<uint8_t> views(4 * 4 * 3);
      const float state[3] = {0.1f, 0.2f, 0.3f};
      for (int n = 0; n < 2; ++n) {
        for (size_t i = 0; i < views.size(); ++i) views[i] = static_cast<uint8_t>(i * 11 + n);
        std::vector<uint8_t> labels(captions.size(), 0);
        labels[n] = 1;
        w.Append(views.data(), labels, states ? state : nullptr);
      }
      w.Close();
    }
    Seed("vlm_dataset", states ? "two_samples_with_states" : "two_samples", RawHdf5(ReadBytes(path)));
    if (!states) {
      // Labels out of range: a 2 where captions are 0/1.
      H5File f = H5File::OpenReadWrite(path);
      std::vector<uint8_t> labels(2 * captions.size(), 0);
      labels[3] = 2;
      f.Write<uint8_t>("labels", {2, static_cast<int64_t>(captions.size())}, labels.data());
      f.Close();
      Seed("vlm_dataset", "label_out_of_range", RawHdf5(ReadBytes(path)));
      Seed("vlm_dataset", "truncated", RawHdf5(Cut(ReadBytes(path), 3000)));
    }
    fs::remove(path);
  }
}

void StoreSeeds() {
  const std::string dir = TempPath("store");
  fs::remove_all(dir);
  {
    store::LifelongStore s = store::LifelongStore::OpenForAppend(dir, fuzz::StoreMeta());
    s.Append({fuzz::StoreEpisode(1, 2, 0), fuzz::StoreEpisode(2, 3, 0)}, "fuzz", "");
    s.Append({fuzz::StoreEpisode(3, 2, 4)}, "images_embeddings", fuzz::kStoreSha);
    const std::vector<store::ShardInfo> shards = s.Shards();
    Seed("store_shard", "two_demos", RawHdf5(ReadBytes(shards[0].path)));
    Seed("store_shard", "images_and_embeddings", RawHdf5(ReadBytes(shards[1].path)));
    Seed("store_shard", "truncated", RawHdf5(Cut(ReadBytes(shards[0].path), 2048)));
    // The sidecar of the fuzz target's shard (two demos of 2 and 3 actions: 7 observations).
    store::ShardEmbeddings e;
    e.dim = 4;
    e.sha256 = fuzz::kStoreSha;
    e.offsets = {0, 3, 7};
    e.rows.assign(7 * 4, 0.125f);
    s.WriteEmbeddings(shards[0], e);
    for (const auto& entry : fs::directory_iterator(fs::path(dir) / "shards")) {
      if (entry.path().filename().string().find(".vlm-") != std::string::npos) {
        Seed("store_sidecar", "sidecar", RawHdf5(ReadBytes(entry.path().string())));
      }
    }
    Seed("store_meta", "store_json", ReadBytes(dir + "/store.json"));
    // Counts that disagree with the datasets: data's total and a demo's num_samples.
    H5File f = H5File::OpenReadWrite(shards[0].path);
    f.SetIntAttribute("data", "total", 1000000);
    f.SetIntAttribute("data/demo_1", "num_samples", 1 << 30);
    f.Close();
    Seed("store_shard", "counts_disagree", RawHdf5(ReadBytes(shards[0].path)));
    // Recipes on the targets' own valid files: a few edits each, the bytes the recipe reads.
    for (const char* target : {"vlm_dataset", "store_shard", "store_sidecar"}) {
      Seed(target, "recipe_a", Recipe(std::string("\x03\x00\x01\x02\x05\x07\x10\x20\x30\x40", 10)));
      Seed(target, "recipe_b", Recipe(std::string("\x05\x01\x00\x03\x02\x04\x06\x08\xff\x7f\x01\x00", 12)));
    }
  }
  nlohmann::json meta = nlohmann::json::parse(ReadBytes(dir + "/store.json"));
  meta["physics_size"] = 0;
  Seed("store_meta", "physics_size_0", meta.dump());
  meta["version"] = 2;
  Seed("store_meta", "version_2", meta.dump());
  fs::remove_all(dir);
}

// ---- videos ----

void VideoSeeds() {
  for (const auto& [name, codec] : {std::pair<const char*, VideoCodec>{"h264.mp4", VideoCodec::kAuto},
                                    {"mpeg4.avi", VideoCodec::kMpeg4}}) {
    const std::string path = TempPath(name);
    {
      VideoWriter w(path, 16, 8, 10, codec);
      for (int i = 0; i < 3; ++i) {
        RgbImage frame(16, 8);
        for (size_t k = 0; k < frame.pixels.size(); ++k) frame.pixels[k] = static_cast<uint8_t>(k * 3 + i * 40);
        w.AddFrame(frame);
      }
      w.Close();
    }
    const std::vector<uint8_t> bytes = ReadBytes(path);
    Seed("video", name, bytes);
    if (codec == VideoCodec::kAuto) Seed("video", "truncated.mp4", Cut(bytes, bytes.size() / 2));
    fs::remove(path);
  }
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: %s OUT_DIR   (writes OUT_DIR/<target>/<seed>)\n", argv[0]);
    return 2;
  }
  g_out = argv[1];
  try {
    SafetensorsSeeds();
    StateDictSeeds();
    TextSeeds();
    PlanCacheSeeds();
    ConfigSeeds();
    MetricsSeeds();
    CheckpointSeeds();
    EpisodeSeeds();
    CommandConfigSeeds();
    VlmDatasetSeeds();
    StoreSeeds();
    VideoSeeds();
  } catch (const std::exception& e) {
    std::fprintf(stderr, "fuzz_seed_writer: %s\n", e.what());
    return 1;
  }
  return 0;
}
