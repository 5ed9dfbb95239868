#include "store/shard_layout.h"

#include <cmath>
#include <cstring>
#include <string>
#include <vector>

#include "core/error.h"
#include "core/text.h"

namespace lcagent::store {
namespace {

// gzip level of every dataset: a middle setting (io/hdf5_file.h), most of the size gain for far
// less time than 9.
constexpr int kGzipLevel = 4;

static_assert(sizeof(std::array<float, 2>) == 2 * sizeof(float), "actions are stored as a flat [T, 2] array");
static_assert(sizeof(std::array<float, kObsStateSize>) == kObsStateSize * sizeof(float), "flat [T + 1, 15] states");
static_assert(sizeof(std::array<uint8_t, kNumCaptions>) == kNumCaptions, "flat [T + 1, 9] captions");

std::string ImageKey(const std::string& camera) { return camera + "_image"; }

// Throws unless dataset `name` holds `type` elements of exactly `shape`.
void ExpectDataset(const H5File& f, const std::string& name, H5Type type, const std::vector<int64_t>& shape) {
  const H5DatasetInfo info = f.Info(name);  // names a missing dataset, and an element type H5File does not map
  if (info.type != type || info.shape != shape) {
    throw Error(f.path() + ": '" + name + "' is " + H5TypeName(info.type) + " " + ShapeText(info.shape) +
                ", expected " + H5TypeName(type) + " " + ShapeText(shape));
  }
}

template <typename T>
std::vector<T> ReadExactly(const H5File& f, const std::string& name, const std::vector<int64_t>& shape) {
  ExpectDataset(f, name, H5TypeOf<T>::kType, shape);
  return f.Read<T>(name).data;
}

// Row `row` of a [rows, ...] dataset whose shape was checked already.
template <typename T>
std::vector<T> ReadRow(const H5File& f, const std::string& name, int64_t row) {
  return f.ReadRows<T>(name, row, 1).data;
}

}  // namespace

std::string DemoGroup(int64_t index) { return "data/demo_" + std::to_string(index); }

bool IsSha256Hex(const std::string& text) {
  if (text.size() != 64) return false;
  for (char c : text) {
    if (!((c >= '0' && c <= '9') || (c >= 'a' && c <= 'f'))) return false;
  }
  return true;
}

void CheckEpisode(const StoredEpisode& e, const StoreMeta& meta, const std::string& what) {
  const int64_t t = e.actions_count();
  const std::string pre = what + ": ";
  if (t < 1) throw Error(pre + "no actions (an episode needs T >= 1 steps; robomimic keeps o_T only as next_obs)");
  const std::string obs =
      " (T + 1 = " + std::to_string(t + 1) + " observations for T = " + std::to_string(t) + " actions)";
  auto rows = [&](const char* field, size_t have, size_t per_row) {
    if (have != static_cast<size_t>(t + 1) * per_row) {
      throw Error(pre + field + " has " + std::to_string(have) + " values, expected " +
                  std::to_string(static_cast<size_t>(t + 1) * per_row) + obs);
    }
  };
  rows("obs_state", e.obs_state.size(), 1);
  rows("captions", e.captions.size(), 1);
  for (size_t i = 0; i < e.captions.size(); ++i) {
    for (int c = 0; c < kNumCaptions; ++c) {
      if (e.captions[i][c] > 1) {
        throw Error(pre + "captions[" + std::to_string(i) + "][" + std::to_string(c) + "] is " +
                    std::to_string(e.captions[i][c]) + ", expected 0 or 1 (the annotator's truth)");
      }
    }
  }
  rows("physics", e.physics.size(), static_cast<size_t>(meta.physics_size));
  if (meta.cameras.empty()) {
    if (!e.images.empty()) throw Error(pre + "images given, but this store keeps none (its meta has no cameras)");
  } else {
    const size_t frame = static_cast<size_t>(meta.image_height) * meta.image_width * 3;
    if (e.images.size() != static_cast<size_t>(t + 1) * meta.cameras.size() * frame) {
      throw Error(pre + "images has " + std::to_string(e.images.size()) + " bytes, expected " +
                  std::to_string(static_cast<size_t>(t + 1) * meta.cameras.size() * frame) + " (" +
                  std::to_string(t + 1) + " observations x " + std::to_string(meta.cameras.size()) + " cameras x " +
                  std::to_string(meta.image_height) + " x " + std::to_string(meta.image_width) +
                  " x 3): this store keeps images");
    }
  }
  if (!e.embeddings.empty() || e.embed_dim != 0) {
    if (e.embed_dim < 1) throw Error(pre + "embeddings given with embed_dim " + std::to_string(e.embed_dim));
    rows("embeddings", e.embeddings.size(), static_cast<size_t>(e.embed_dim));
  }
  if (e.reward_step < 0 || e.reward_step > t) {
    throw Error(pre + "reward_step " + std::to_string(e.reward_step) + " outside [0, " + std::to_string(t) +
                "] (0: no reward; k: after action k)");
  }
  if (e.task.empty()) throw Error(pre + "task is empty");
}

void WriteDemo(H5File& f, int64_t index, const StoredEpisode& e, const StoreMeta& meta) {
  const std::string g = DemoGroup(index);
  const int64_t t = e.actions_count();
  const int64_t p = meta.physics_size;
  const H5DatasetOptions rows{kGzipLevel, 0};
  f.Write<float>(g + "/actions", {t, 2}, e.actions.front().data(), rows);
  std::vector<float> rewards(static_cast<size_t>(t), 0.0f);
  if (e.reward_step > 0) rewards[static_cast<size_t>(e.reward_step - 1)] = 1.0f;
  f.Write<float>(g + "/rewards", {t}, rewards.data(), rows);
  std::vector<int64_t> dones(static_cast<size_t>(t), 0);
  dones.back() = 1;
  f.Write<int64_t>(g + "/dones", {t}, dones.data(), rows);
  f.Write<double>(g + "/states", {t, p}, e.physics.data(), rows);
  f.Write<double>(g + "/final_state", {p}, e.physics.data() + t * p, rows);
  // obs holds o_0 .. o_{T-1}, next_obs o_1 .. o_T: the same rows shifted by one.
  for (const auto& [group, first] : {std::pair<const char*, int64_t>{"/obs/", 0}, {"/next_obs/", 1}}) {
    f.Write<float>(g + group + "state", {t, kObsStateSize}, e.obs_state[first].data(), rows);
    f.Write<uint8_t>(g + group + "captions", {t, kNumCaptions}, e.captions[first].data(), rows);
  }
  if (!meta.cameras.empty()) {
    const size_t frame = static_cast<size_t>(meta.image_height) * meta.image_width * 3;
    const size_t cams = meta.cameras.size();
    std::vector<uint8_t> frames(static_cast<size_t>(t) * frame);
    for (size_t c = 0; c < cams; ++c) {
      for (const auto& [group, first] : {std::pair<const char*, int64_t>{"/obs/", 0}, {"/next_obs/", 1}}) {
        for (int64_t i = 0; i < t; ++i) {  // observation-major in memory, one dataset per camera in the file
          std::memcpy(frames.data() + i * frame, e.images.data() + ((i + first) * cams + c) * frame, frame);
        }
        // One frame per chunk: a reader of one step decompresses one frame.
        f.Write<uint8_t>(g + group + ImageKey(meta.cameras[c]), {t, meta.image_height, meta.image_width, 3},
                         frames.data(), {kGzipLevel, 1});
      }
    }
  }
  f.SetIntAttribute(g, "num_samples", t);
  f.SetStringAttribute(g, "task", e.task);
  f.SetUIntAttribute(g, "seed", e.seed);
  f.SetStringAttribute(g, "run", e.run);
  f.SetIntAttribute(g, "episode", e.episode);
  f.SetIntAttribute(g, "reward_step", e.reward_step);
}

int64_t CountDemos(const H5File& f) {
  if (!f.HasGroup("data")) throw Error(f.path() + ": no group 'data' (not a robomimic file)");
  const std::vector<std::string> members = f.GroupMembers("data");
  std::vector<bool> seen(members.size(), false);
  for (const std::string& m : members) {
    size_t i = 0;
    bool ok = m.size() > 5 && m.compare(0, 5, "demo_") == 0 && m.size() <= 5 + 12;
    if (ok) {
      for (size_t k = 5; k < m.size(); ++k) ok = ok && m[k] >= '0' && m[k] <= '9';
      ok = ok && (m.size() == 6 || m[5] != '0');
    }
    if (ok) i = std::stoull(m.substr(5));
    if (!ok || i >= members.size() || seen[i]) {
      throw Error(f.path() + ": 'data/" + m + "' is not one of demo_0 .. demo_" + std::to_string(members.size() - 1) +
                  " (data holds only demos, numbered from 0 without gaps)");
    }
    seen[i] = true;
  }
  return static_cast<int64_t>(members.size());
}

int64_t DemoSamples(const H5File& f, int64_t index) {
  const int64_t t = f.GetIntAttribute(DemoGroup(index), "num_samples");
  if (t < 1) {
    throw Error(f.path() + ": '" + DemoGroup(index) + "' has num_samples " + std::to_string(t) + ", expected >= 1");
  }
  return t;
}

StoredEpisode ReadDemo(const H5File& f, int64_t index, const StoreMeta& meta, bool with_images) {
  const std::string g = DemoGroup(index);
  const int64_t t = DemoSamples(f, index);
  const int64_t p = meta.physics_size;
  StoredEpisode e;
  e.task = f.GetStringAttribute(g, "task");
  e.seed = f.GetUIntAttribute(g, "seed");
  e.run = f.GetStringAttribute(g, "run");
  e.episode = f.GetIntAttribute(g, "episode");
  const int64_t reward_step = f.GetIntAttribute(g, "reward_step");
  if (reward_step < 0 || reward_step > t) {
    throw Error(f.path() + ": '" + g + "' has reward_step " + std::to_string(reward_step) + " outside [0, " +
                std::to_string(t) + "]");
  }
  e.reward_step = static_cast<int>(reward_step);
  ExpectDataset(f, g + "/rewards", H5Type::kFloat32, {t});
  ExpectDataset(f, g + "/dones", H5Type::kInt64, {t});

  const std::vector<float> actions = ReadExactly<float>(f, g + "/actions", {t, 2});
  e.actions.resize(static_cast<size_t>(t));
  std::memcpy(e.actions.data(), actions.data(), actions.size() * sizeof(float));

  e.physics = ReadExactly<double>(f, g + "/states", {t, p});
  const std::vector<double> last = ReadExactly<double>(f, g + "/final_state", {p});
  e.physics.insert(e.physics.end(), last.begin(), last.end());

  // o_0 .. o_{T-1} from obs, o_T from the last row of next_obs.
  std::vector<float> state = ReadExactly<float>(f, g + "/obs/state", {t, kObsStateSize});
  ExpectDataset(f, g + "/next_obs/state", H5Type::kFloat32, {t, kObsStateSize});
  const std::vector<float> state_t = ReadRow<float>(f, g + "/next_obs/state", t - 1);
  state.insert(state.end(), state_t.begin(), state_t.end());
  e.obs_state.resize(static_cast<size_t>(t + 1));
  std::memcpy(e.obs_state.data(), state.data(), state.size() * sizeof(float));

  std::vector<uint8_t> captions = ReadExactly<uint8_t>(f, g + "/obs/captions", {t, kNumCaptions});
  ExpectDataset(f, g + "/next_obs/captions", H5Type::kUInt8, {t, kNumCaptions});
  const std::vector<uint8_t> captions_t = ReadRow<uint8_t>(f, g + "/next_obs/captions", t - 1);
  captions.insert(captions.end(), captions_t.begin(), captions_t.end());
  e.captions.resize(static_cast<size_t>(t + 1));
  std::memcpy(e.captions.data(), captions.data(), captions.size());

  if (with_images && !meta.cameras.empty()) {
    const std::vector<int64_t> shape = {t, meta.image_height, meta.image_width, 3};
    const size_t frame = static_cast<size_t>(meta.image_height) * meta.image_width * 3;
    const size_t cams = meta.cameras.size();
    // Every camera's datasets checked before the buffer is sized: t is an attribute and the image
    // size store.json's, so only datasets that hold that many frames may justify the allocation.
    for (const std::string& camera : meta.cameras) {
      ExpectDataset(f, g + "/obs/" + ImageKey(camera), H5Type::kUInt8, shape);
      ExpectDataset(f, g + "/next_obs/" + ImageKey(camera), H5Type::kUInt8, shape);
    }
    e.images.resize(static_cast<size_t>(t + 1) * cams * frame);
    for (size_t c = 0; c < cams; ++c) {
      const std::vector<uint8_t> frames = ReadExactly<uint8_t>(f, g + "/obs/" + ImageKey(meta.cameras[c]), shape);
      const std::string next = g + "/next_obs/" + ImageKey(meta.cameras[c]);
      ExpectDataset(f, next, H5Type::kUInt8, shape);
      const std::vector<uint8_t> frame_t = ReadRow<uint8_t>(f, next, t - 1);
      for (int64_t i = 0; i <= t; ++i) {
        const uint8_t* from = i < t ? frames.data() + i * frame : frame_t.data();
        std::memcpy(e.images.data() + (i * cams + c) * frame, from, frame);
      }
    }
  }
  return e;
}

std::vector<std::string> CheckDemoContent(const H5File& f, int64_t index, const StoreMeta& meta) {
  std::vector<std::string> problems;
  const std::string g = DemoGroup(index);
  auto problem = [&](const std::string& what) { problems.push_back(f.path() + ": '" + g + "/" + what); };
  const int64_t t = DemoSamples(f, index);
  const int64_t reward_step = f.GetIntAttribute(g, "reward_step");
  const std::vector<int64_t> dones = ReadExactly<int64_t>(f, g + "/dones", {t});
  for (int64_t i = 0; i < t; ++i) {
    if (dones[i] != (i == t - 1 ? 1 : 0)) {
      problem("dones' is " + std::to_string(dones[i]) + " at step " + std::to_string(i) +
              ", expected 1 at the last step only");
      break;
    }
  }
  const std::vector<float> rewards = ReadExactly<float>(f, g + "/rewards", {t});
  for (int64_t i = 0; i < t; ++i) {
    if (rewards[i] != (i + 1 == reward_step ? 1.0f : 0.0f)) {
      problem("rewards' is " + std::to_string(rewards[i]) + " at step " + std::to_string(i) + ", but reward_step is " +
              std::to_string(reward_step));
      break;
    }
  }
  // next_obs row i must be obs row i + 1 (both hold o_{i+1}).
  auto shifted = [&](const std::string& key, const auto& obs, const auto& next, size_t row) {
    for (int64_t i = 0; i + 1 < t; ++i) {
      if (std::memcmp(&next[i * row], &obs[(i + 1) * row], row * sizeof(obs[0])) != 0) {
        problem("next_obs/" + key + "' row " + std::to_string(i) + " differs from obs/" + key + " row " +
                std::to_string(i + 1) + " (both are o_" + std::to_string(i + 1) + ")");
        return;
      }
    }
  };
  const std::vector<int64_t> state_shape = {t, kObsStateSize};
  shifted("state", ReadExactly<float>(f, g + "/obs/state", state_shape),
          ReadExactly<float>(f, g + "/next_obs/state", state_shape), kObsStateSize);
  const std::vector<int64_t> caption_shape = {t, kNumCaptions};
  const std::vector<uint8_t> captions = ReadExactly<uint8_t>(f, g + "/obs/captions", caption_shape);
  const std::vector<uint8_t> next_captions = ReadExactly<uint8_t>(f, g + "/next_obs/captions", caption_shape);
  shifted("captions", captions, next_captions, kNumCaptions);
  for (const std::vector<uint8_t>* c : {&captions, &next_captions}) {
    for (uint8_t v : *c) {
      if (v > 1) {
        problem(std::string(c == &captions ? "obs" : "next_obs") + "/captions' holds " + std::to_string(v) +
                ", expected 0 or 1");
        break;
      }
    }
  }
  for (const double x : ReadExactly<double>(f, g + "/states", {t, meta.physics_size})) {
    if (!std::isfinite(x)) {
      problem("states' holds a non-finite value");
      break;
    }
  }
  if (!meta.cameras.empty()) {
    const std::vector<int64_t> shape = {t, meta.image_height, meta.image_width, 3};
    const size_t frame = static_cast<size_t>(meta.image_height) * meta.image_width * 3;
    for (const std::string& camera : meta.cameras) {
      const std::string key = ImageKey(camera);
      shifted(key, ReadExactly<uint8_t>(f, g + "/obs/" + key, shape),
              ReadExactly<uint8_t>(f, g + "/next_obs/" + key, shape), frame);
    }
  }
  return problems;
}

void CheckEmbeddings(const ShardEmbeddings& e, const std::vector<int64_t>& observations) {
  if (!IsSha256Hex(e.sha256)) {
    throw Error("embedding sha256 '" + e.sha256 + "' is not a SHA-256 in lower-case hex (64 characters)");
  }
  if (e.dim < 1) throw Error("embedding dim " + std::to_string(e.dim) + ", expected >= 1");
  if (e.offsets.size() != observations.size() + 1) {
    throw Error("embedding offsets has " + std::to_string(e.offsets.size()) +
                " entries, expected demos + 1 = " + std::to_string(observations.size() + 1));
  }
  int64_t row = 0;
  for (size_t i = 0; i <= observations.size(); ++i) {
    if (e.offsets[i] != row) {
      throw Error("embedding offsets[" + std::to_string(i) + "] is " + std::to_string(e.offsets[i]) + ", expected " +
                  std::to_string(row) + " (demo " + std::to_string(i == 0 ? 0 : i - 1) + " has " +
                  std::to_string(i == 0 ? observations[0] : observations[i - 1]) + " observations)");
    }
    if (i < observations.size()) row += observations[i];
  }
  if (e.rows.size() != static_cast<size_t>(row) * static_cast<size_t>(e.dim)) {
    throw Error("embedding rows hold " + std::to_string(e.rows.size()) + " floats, expected " + std::to_string(row) +
                " observations x " + std::to_string(e.dim));
  }
}

void WriteEmbeddingGroup(H5File& f, const ShardEmbeddings& e) {
  const int64_t rows = static_cast<int64_t>(e.rows.size()) / e.dim;
  f.Write<float>("vlm/embeddings", {rows, e.dim}, e.rows.data(), {kGzipLevel, 0});
  f.Write<int64_t>("vlm/offsets", {static_cast<int64_t>(e.offsets.size())}, e.offsets.data(), {kGzipLevel, 0});
  f.SetStringAttribute("vlm/embeddings", "sha256", e.sha256);
}

bool HasEmbeddingGroup(const H5File& f) { return f.HasDataset("vlm/embeddings"); }

void EmbeddingGroupInfo(const H5File& f, std::string* sha256, int* dim) {
  const H5DatasetInfo info = f.Info("vlm/embeddings");
  if (info.type != H5Type::kFloat32 || info.shape.size() != 2) {
    throw Error(f.path() + ": 'vlm/embeddings' is " + H5TypeName(info.type) + " " + ShapeText(info.shape) +
                ", expected float32 [N, D]");
  }
  *sha256 = f.GetStringAttribute("vlm/embeddings", "sha256");
  *dim = static_cast<int>(info.shape[1]);
}

ShardEmbeddings ReadEmbeddingGroup(const H5File& f, const std::vector<int64_t>& observations) {
  ShardEmbeddings e;
  EmbeddingGroupInfo(f, &e.sha256, &e.dim);
  e.rows = f.Read<float>("vlm/embeddings").data;
  e.offsets = ReadExactly<int64_t>(f, "vlm/offsets", {static_cast<int64_t>(observations.size()) + 1});
  try {
    CheckEmbeddings(e, observations);
  } catch (const Error& err) {
    throw Error(f.path() + ": vlm/: " + err.what());
  }
  return e;
}

}  // namespace lcagent::store
