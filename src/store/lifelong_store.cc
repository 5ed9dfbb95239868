#include "store/lifelong_store.h"

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>
#include <tuple>
#include <utility>

#include "core/error.h"
#include "core/files.h"
#include "io/hdf5_file.h"
#include "store/shard_layout.h"
#include "store/store_lock.h"

namespace lcagent::store {
namespace {

namespace fs = std::filesystem;

constexpr const char* kMetaFile = "store.json";
constexpr const char* kLockFile = "LOCK";
constexpr const char* kShardsDir = "shards";
constexpr const char* kTmpSuffix = ".tmp";
constexpr const char* kSidecarTag = ".vlm-";
constexpr size_t kMaxKeyLength = 128;
// Every file the store writes is written whole and closed before it is renamed into place, so the
// 1.10 format's "open for writing" mark never reaches a reader, and its compact indexes make a
// shard without images a third of the size (io/hdf5_file.h).
constexpr H5FileOptions kFileFormat{/*format_1_10=*/true};

bool EndsWith(const std::string& s, const std::string& suffix) {
  return s.size() >= suffix.size() && s.compare(s.size() - suffix.size(), suffix.size(), suffix) == 0;
}

bool IsHex(const std::string& s) {
  return std::all_of(s.begin(), s.end(), [](char c) { return (c >= '0' && c <= '9') || (c >= 'a' && c <= 'f'); });
}

// Why `key` cannot name a shard, or "" when it can. Keys become file names, and the listing is
// parsed back into (number, key, sidecar sha), so they keep to characters that cannot confuse it.
std::string KeyProblem(const std::string& key) {
  if (key.empty()) return "is empty";
  if (key.size() > kMaxKeyLength) return "is longer than " + std::to_string(kMaxKeyLength) + " characters";
  for (char c : key) {
    if (!std::isalnum(static_cast<unsigned char>(c)) && c != '_' && c != '-' && c != '.') {
      return "holds '" + std::string(1, c) + "' (letters, digits, '_', '-' and '.' only)";
    }
  }
  if (key.front() == '.') return "starts with '.'";
  if (key.find(kSidecarTag) != std::string::npos) {
    return std::string("contains '") + kSidecarTag + "' (sidecar names use it)";
  }
  return "";
}

// The shard number as the listing sorts it: at least six digits.
std::string NumberText(int64_t n) {
  std::string s = std::to_string(n);
  if (s.size() < 6) s.insert(0, 6 - s.size(), '0');
  return s;
}

// One entry of shards/, parsed from its name.
struct Entry {
  enum Kind { kShard, kSidecar, kTmp, kUnknown } kind = kUnknown;
  std::string name;  // file name
  int64_t number = -1;
  std::string key;
  std::string sha8;  // sidecars: first 8 hex of the VLM's sha256
};

Entry ParseEntry(const std::string& name) {
  Entry e;
  e.name = name;
  if (EndsWith(name, kTmpSuffix)) {
    e.kind = Entry::kTmp;
    return e;
  }
  if (!EndsWith(name, ".hdf5")) return e;
  std::string stem = name.substr(0, name.size() - 5);
  bool sidecar = false;
  const size_t tag = stem.rfind(kSidecarTag);
  if (tag != std::string::npos && stem.size() - tag == 5 + 8 && IsHex(stem.substr(tag + 5))) {
    sidecar = true;
    e.sha8 = stem.substr(tag + 5);
    stem = stem.substr(0, tag);
  }
  const size_t us = stem.find('_');
  if (us == std::string::npos || us < 6 || us > 15) return e;
  for (size_t i = 0; i < us; ++i) {
    if (stem[i] < '0' || stem[i] > '9') return e;
  }
  e.key = stem.substr(us + 1);
  if (!KeyProblem(e.key).empty()) return e;
  e.number = std::stoll(stem.substr(0, us));
  e.kind = sidecar ? Entry::kSidecar : Entry::kShard;
  return e;
}

struct Listing {
  std::vector<Entry> shards;    // in write order
  std::vector<Entry> sidecars;  // in shard order
  std::vector<Entry> tmp, unknown;
};

// The sorted listing of shards/: the store's index (there is no other file to keep consistent).
Listing ListShards(const std::string& shards_dir, const std::string& where) {
  Listing l;
  std::error_code ec;
  fs::directory_iterator it(shards_dir, ec);
  if (ec) throw Error(where + ": cannot list '" + shards_dir + "': " + ec.message());
  for (; it != fs::directory_iterator(); it.increment(ec)) {
    if (ec) throw Error(where + ": cannot list '" + shards_dir + "': " + ec.message());
    Entry e = ParseEntry(it->path().filename().string());
    switch (e.kind) {
      case Entry::kShard: l.shards.push_back(std::move(e)); break;
      case Entry::kSidecar: l.sidecars.push_back(std::move(e)); break;
      case Entry::kTmp: l.tmp.push_back(std::move(e)); break;
      case Entry::kUnknown: l.unknown.push_back(std::move(e)); break;
    }
  }
  auto order = [](const Entry& a, const Entry& b) {
    return std::tie(a.number, a.key, a.sha8) < std::tie(b.number, b.key, b.sha8);
  };
  std::sort(l.shards.begin(), l.shards.end(), order);
  std::sort(l.sidecars.begin(), l.sidecars.end(), order);
  return l;
}

nlohmann::json MetaJson(const StoreMeta& m) {
  return {{"format", kStoreFormat},         {"version", kStoreVersion}, {"env_args", m.env_args},
          {"physics_size", m.physics_size}, {"cameras", m.cameras},     {"image_height", m.image_height},
          {"image_width", m.image_width}};
}

// The env_args every shard carries: the meta's, tagged with the store's format and version.
nlohmann::json ShardEnvArgs(const StoreMeta& m) {
  nlohmann::json j = m.env_args;
  j["lcagent_store"] = {{"format", kStoreFormat}, {"version", kStoreVersion}};
  return j;
}

// Throws naming the first field of `m` a store cannot be made with.
void CheckMeta(const StoreMeta& m, const std::string& where) {
  const std::string pre = where + ": meta: ";
  const nlohmann::json& a = m.env_args;
  if (!a.is_object() || !a.contains("env_name") || !a["env_name"].is_string() || !a.contains("type") ||
      !a["type"].is_number_integer() || !a.contains("env_kwargs") || !a["env_kwargs"].is_object()) {
    const std::string want = "env_args must be an object with env_name (text), type (integer) and env_kwargs (object)";
    throw Error(pre + want + ", as robomimic reads it; got " + a.dump());
  }
  if (m.physics_size < 1) throw Error(pre + "physics_size " + std::to_string(m.physics_size) + ", expected >= 1");
  std::set<std::string> names;
  for (const std::string& c : m.cameras) {
    if (c.empty() || c.find('/') != std::string::npos) {
      throw Error(pre + "camera name '" + c + "' is empty or holds '/'");
    }
    if (!names.insert(c).second) throw Error(pre + "camera '" + c + "' is listed twice");
  }
  if (!m.cameras.empty() && (m.image_height < 1 || m.image_width < 1)) {
    throw Error(pre + "image size " + std::to_string(m.image_height) + " x " + std::to_string(m.image_width) +
                " with cameras; expected >= 1 each");
  }
}

// Parses store.json, refusing another format or version before reading any field.
StoreMeta ParseMeta(const std::string& path, const std::string& where) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw Error(where + ": cannot read '" + path + "': " + std::strerror(errno));
  std::stringstream text;
  text << in.rdbuf();
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(text.str());
  } catch (const nlohmann::json::exception& e) {
    throw Error(where + ": '" + path + "' is not JSON (" + e.what() + ")");
  }
  if (!j.is_object() || !j.contains("format") || j["format"] != kStoreFormat) {
    throw Error(where + ": '" + path + "' is not the description of a lifelong store (format '" +
                (j.is_object() && j.contains("format") ? j["format"].dump() : std::string("missing")) +
                "', expected '" + kStoreFormat + "')");
  }
  if (!j.contains("version") || !j["version"].is_number_integer() || j["version"].get<int>() != kStoreVersion) {
    const std::string version = j.contains("version") ? j["version"].dump() : "missing";
    throw Error(where + " is of format version " + version + "; this lcagent reads version " +
                std::to_string(kStoreVersion) + " only: use the lcagent that made it, or another --store");
  }
  StoreMeta m;
  // A size is an int: checked here, since get<int> of a float (1e30) is a cast whose result is
  // undefined behaviour out of range, and of a large integer a silent cut.
  auto size = [&](const char* key) {
    const nlohmann::json& v = j.at(key);
    if (!v.is_number_integer() || (v.is_number_unsigned() ? v.get<uint64_t>() > uint64_t{INT32_MAX}
                                                          : v.get<int64_t>() < 0 || v.get<int64_t>() > INT32_MAX)) {
      throw Error(where + ": '" + path + "': " + key + " must be a whole number in 0.." + std::to_string(INT32_MAX) +
                  ", got " + v.dump());
    }
    return static_cast<int>(v.get<int64_t>());
  };
  try {
    m.env_args = j.at("env_args");
    m.physics_size = size("physics_size");
    m.cameras = j.at("cameras").get<std::vector<std::string>>();
    m.image_height = size("image_height");
    m.image_width = size("image_width");
  } catch (const nlohmann::json::exception& e) {
    throw Error(where + ": '" + path + "' lacks a field or holds one of the wrong type (" + e.what() + ")");
  }
  CheckMeta(m, where);
  return m;
}

// The first difference between two JSON values, as "<path> <store's> in the store, <here> here".
std::optional<std::string> JsonDifference(const nlohmann::json& store, const nlohmann::json& here,
                                          const std::string& path) {
  if (store.is_object() && here.is_object()) {
    std::set<std::string> keys;
    for (auto it = store.begin(); it != store.end(); ++it) keys.insert(it.key());
    for (auto it = here.begin(); it != here.end(); ++it) keys.insert(it.key());
    for (const std::string& k : keys) {
      const std::string sub = path + "." + k;
      if (!store.contains(k)) return sub + " absent in the store, " + here[k].dump() + " here";
      if (!here.contains(k)) return sub + " " + store[k].dump() + " in the store, absent here";
      if (auto d = JsonDifference(store[k], here[k], sub)) return d;
    }
    return std::nullopt;
  }
  if (store != here) return path + " " + store.dump() + " in the store, " + here.dump() + " here";
  return std::nullopt;
}

std::optional<std::string> MetaDifference(const StoreMeta& store, const StoreMeta& here) {
  if (auto d = JsonDifference(store.env_args, here.env_args, "env_args")) return d;
  const nlohmann::json a = MetaJson(store), b = MetaJson(here);
  for (const char* field : {"physics_size", "cameras", "image_height", "image_width"}) {
    if (a[field] != b[field]) {
      return std::string(field) + " " + a[field].dump() + " in the store, " + b[field].dump() + " here";
    }
  }
  return std::nullopt;
}

// T + 1 of every demo of an open shard, in order.
std::vector<int64_t> ObservationCounts(const H5File& f) {
  const int64_t demos = CountDemos(f);
  std::vector<int64_t> obs(static_cast<size_t>(demos));
  for (int64_t i = 0; i < demos; ++i) obs[static_cast<size_t>(i)] = DemoSamples(f, i) + 1;
  return obs;
}

std::string SidecarPath(const ShardInfo& shard, const std::string& sha256) {
  return shard.path.substr(0, shard.path.size() - 5) + kSidecarTag + sha256.substr(0, 8) + ".hdf5";
}

// Runs `write(tmp)`, then publishes tmp as `final_path`; on any failure removes tmp and throws
// `what` + the reason. Nothing is left under either name unless the whole file made it.
template <typename Write>
void WriteWhole(const std::string& final_path, const std::string& what, Write&& write) {
  try {
    ReplaceFile(final_path, write, Durability::kFsync);  // its temporary is final_path + kTmpSuffix
  } catch (const std::exception& e) {
    throw Error(what + ": " + e.what());
  }
}

// Problem text: prefixed with `path` unless the message names it already.
std::string Problem(const std::string& path, const std::string& text) {
  return text.find(path) != std::string::npos ? text : path + ": " + text;
}

}  // namespace

struct LifelongStore::Impl {
  std::string dir;
  StoreMeta meta;
  std::optional<StoreLock> lock;  // held while open for appending
  std::set<std::string> keys;     // of the listed shards (appending only)
  int64_t next_number = 0;        // of the next shard (appending only)

  std::string Where() const { return "lifelong store '" + dir + "'"; }
  std::string ShardsDir() const { return (fs::path(dir) / kShardsDir).string(); }
  Listing List() const { return ListShards(ShardsDir(), Where()); }
  std::string ShardPath(const Entry& e) const { return (fs::path(ShardsDir()) / e.name).string(); }
  void RequireWritable(const std::string& what) const {
    if (!lock) {
      throw Error(Where() + ": " + what + " needs the store open for appending (LifelongStore::OpenForAppend)");
    }
  }
};

LifelongStore::LifelongStore(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
LifelongStore::LifelongStore(LifelongStore&&) noexcept = default;
LifelongStore& LifelongStore::operator=(LifelongStore&&) noexcept = default;
LifelongStore::~LifelongStore() = default;

const std::string& LifelongStore::dir() const { return impl_->dir; }
const StoreMeta& LifelongStore::meta() const { return impl_->meta; }

LifelongStore LifelongStore::OpenForAppend(const std::string& dir, const StoreMeta& meta) {
  auto impl = std::make_unique<Impl>();
  impl->dir = dir;
  const std::string where = impl->Where();
  CheckMeta(meta, where);
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec) throw Error(where + ": cannot create the directory: " + ec.message());
  impl->lock.emplace(StoreLock::Acquire((fs::path(dir) / kLockFile).string(), where));

  const std::string meta_path = (fs::path(dir) / kMetaFile).string();
  const std::string shards = impl->ShardsDir();
  if (fs::exists(meta_path, ec)) {
    impl->meta = ParseMeta(meta_path, where);
    if (auto d = MetaDifference(impl->meta, meta)) {
      throw Error(where + " was made for another setup: " + *d +
                  "; a store keeps one env and camera setup: use another --store for this one");
    }
    if (!fs::is_directory(shards, ec)) throw Error(where + ": '" + shards + "' is missing (the store is damaged)");
  } else {
    // A new store: only a killed creator's leftovers may be here (LOCK, store.json.tmp, shards/ of .tmp files).
    for (const auto& entry : fs::directory_iterator(dir)) {
      const std::string name = entry.path().filename().string();
      bool leftover = name == kLockFile || name == std::string(kMetaFile) + kTmpSuffix;
      if (name == kShardsDir && entry.is_directory()) {
        leftover = true;
        for (const auto& inner : fs::directory_iterator(entry.path())) {
          leftover = leftover && EndsWith(inner.path().filename().string(), kTmpSuffix);
        }
      }
      if (!leftover) {
        throw Error(where + " holds '" + name + "' but no " + kMetaFile +
                    ": not a lifelong store; give --store an empty or new directory");
      }
    }
    fs::create_directories(shards, ec);
    if (ec) throw Error(where + ": cannot create '" + shards + "': " + ec.message());
    SyncDirectory(dir);  // shards/ exists before store.json names the store
    impl->meta = meta;
    WriteWhole(meta_path, where + ": cannot write " + kMetaFile,
               [&](const std::string& tmp) { WriteTextFile(tmp, MetaJson(meta).dump(2) + "\n"); });
  }
  // The writer before us may have been killed mid-write: its .tmp files are garbage now.
  fs::remove((fs::path(dir) / kMetaFile).string() + kTmpSuffix, ec);
  const Listing listing = impl->List();
  for (const Entry& e : listing.tmp) {
    fs::remove(impl->ShardPath(e), ec);
    if (ec) throw Error(where + ": cannot remove the stale '" + impl->ShardPath(e) + "': " + ec.message());
  }
  for (const Entry& e : listing.shards) {
    impl->keys.insert(e.key);
    impl->next_number = std::max(impl->next_number, e.number + 1);
  }
  return LifelongStore(std::move(impl));
}

LifelongStore LifelongStore::OpenReadOnly(const std::string& dir) {
  auto impl = std::make_unique<Impl>();
  impl->dir = dir;
  const std::string where = impl->Where();
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) {
    throw Error(where + " does not exist (check the path; a store is made by its first writer)");
  }
  const std::string meta_path = (fs::path(dir) / kMetaFile).string();
  if (!fs::exists(meta_path, ec)) {
    throw Error(where + " holds no " + kMetaFile + ": not a lifelong store (or its creation was interrupted)");
  }
  impl->meta = ParseMeta(meta_path, where);
  if (!fs::is_directory(impl->ShardsDir(), ec)) {
    throw Error(where + ": '" + impl->ShardsDir() + "' is missing (the store is damaged)");
  }
  return LifelongStore(std::move(impl));
}

bool LifelongStore::Append(const std::vector<StoredEpisode>& episodes, const std::string& key,
                           const std::string& embedding_sha256) {
  Impl& s = *impl_;
  const std::string what = s.Where() + ": Append '" + key + "'";
  s.RequireWritable("Append");
  if (const std::string why = KeyProblem(key); !why.empty()) throw Error(what + ": the key " + why);
  if (episodes.empty()) throw Error(what + ": no episodes (a shard holds at least one)");
  const bool embedded = episodes.front().embed_dim != 0 || !episodes.front().embeddings.empty();
  for (size_t i = 0; i < episodes.size(); ++i) {
    const std::string ep = what + ": episode " + std::to_string(i);
    CheckEpisode(episodes[i], s.meta, ep);
    const bool has = episodes[i].embed_dim != 0 || !episodes[i].embeddings.empty();
    if (has != embedded || (has && episodes[i].embed_dim != episodes.front().embed_dim)) {
      throw Error(ep + ": embeddings " + (has ? "of dim " + std::to_string(episodes[i].embed_dim) : "missing") +
                  ", episode 0 " +
                  (embedded ? "has them of dim " + std::to_string(episodes.front().embed_dim) : "has none") +
                  " (a shard's episodes are embedded all by one VLM, or none)");
    }
  }
  if (embedded && !IsSha256Hex(embedding_sha256)) {
    throw Error(what + ": embedding_sha256 '" + embedding_sha256 +
                "' is not a SHA-256 in lower-case hex (the VLM weights' sum, required with embeddings)");
  }
  if (!embedded && !embedding_sha256.empty()) {
    throw Error(what + ": embedding_sha256 given but no episode carries embeddings");
  }
  if (s.keys.count(key)) return false;  // a resumed run re-collected a round the store already holds

  ShardEmbeddings embeddings;
  if (embedded) {
    embeddings.dim = episodes.front().embed_dim;
    embeddings.sha256 = embedding_sha256;
    embeddings.offsets.push_back(0);
    for (const StoredEpisode& e : episodes) {
      embeddings.rows.insert(embeddings.rows.end(), e.embeddings.begin(), e.embeddings.end());
      embeddings.offsets.push_back(embeddings.offsets.back() + e.actions_count() + 1);
    }
  }
  const std::string final_path = (fs::path(s.ShardsDir()) / (NumberText(s.next_number) + "_" + key + ".hdf5")).string();
  try {
    WriteWhole(final_path, "cannot write shard '" + final_path + "'", [&](const std::string& tmp) {
      H5File f = H5File::Create(tmp, kFileFormat);
      f.CreateGroup("data");
      int64_t total = 0;
      for (size_t i = 0; i < episodes.size(); ++i) {
        WriteDemo(f, static_cast<int64_t>(i), episodes[i], s.meta);
        total += episodes[i].actions_count();
      }
      f.SetIntAttribute("data", "total", total);
      f.SetStringAttribute("data", "env_args", ShardEnvArgs(s.meta).dump());
      if (embedded) WriteEmbeddingGroup(f, embeddings);
      f.Close();  // reports a failed final write (full disk) instead of dropping it
    });
  } catch (const Error& e) {
    std::error_code ec;
    if (fs::exists(final_path, ec)) {  // renamed, then the directory's fsync failed: it is listed
      s.keys.insert(key);
      ++s.next_number;
    }
    throw Error(what + ": " + e.what() + "; earlier shards are as they were (is the disk full?)");
  }
  s.keys.insert(key);
  ++s.next_number;
  return true;
}

std::vector<ShardInfo> LifelongStore::Shards() const {
  const Impl& s = *impl_;
  std::vector<ShardInfo> out;
  for (const Entry& e : s.List().shards) {
    ShardInfo info;
    info.path = s.ShardPath(e);
    info.key = e.key;
    std::error_code ec;
    const auto bytes = fs::file_size(info.path, ec);
    info.bytes = ec ? 0 : static_cast<int64_t>(bytes);
    try {
      const H5File f = H5File::Open(info.path);
      info.demos = CountDemos(f);
      info.samples = f.GetIntAttribute("data", "total");
      info.observations = info.samples + info.demos;
      info.has_images = !s.meta.cameras.empty() && info.demos > 0 &&
                        f.HasDataset(DemoGroup(0) + "/obs/" + s.meta.cameras.front() + "_image");
      if (HasEmbeddingGroup(f)) EmbeddingGroupInfo(f, &info.embedding_sha256, &info.embed_dim);
    } catch (const Error& err) {
      info = ShardInfo{info.path, info.key, 0, 0, 0, false, "", 0, info.bytes, err.what()};
    }
    out.push_back(std::move(info));
  }
  return out;
}

std::vector<StoredEpisode> LifelongStore::ReadShard(const ShardInfo& shard, bool with_images) const {
  const Impl& s = *impl_;
  const std::string hint = "; `lcagent store verify " + s.dir + "` lists every damaged shard";
  if (!shard.error.empty()) throw Error(s.Where() + ": cannot read shard '" + shard.path + "': " + shard.error + hint);
  try {
    const H5File f = H5File::Open(shard.path);
    const int64_t demos = CountDemos(f);
    std::vector<StoredEpisode> episodes;
    episodes.reserve(static_cast<size_t>(demos));
    for (int64_t i = 0; i < demos; ++i) episodes.push_back(ReadDemo(f, i, s.meta, with_images));
    if (HasEmbeddingGroup(f)) {
      const ShardEmbeddings e = ReadEmbeddingGroup(f, ObservationCounts(f));
      for (int64_t i = 0; i < demos; ++i) {
        StoredEpisode& ep = episodes[static_cast<size_t>(i)];
        ep.embed_dim = e.dim;
        ep.embeddings.assign(e.rows.begin() + e.offsets[i] * e.dim, e.rows.begin() + e.offsets[i + 1] * e.dim);
      }
    }
    return episodes;
  } catch (const Error& e) {
    throw Error(s.Where() + ": cannot read shard '" + shard.path + "': " + e.what() + hint);
  }
}

namespace {

// The observations per demo as a cache's vlm/offsets gives them, checked against the shard's own
// counts as listed (demos, and samples + demos from data's total): the cheap check for the read
// path (a new task reads every shard's cache), where ObservationCounts opens every demo's
// attributes; Verify still compares each demo's num_samples.
std::vector<int64_t> CountsFromOffsets(const H5File& cache, const ShardInfo& shard) {
  const std::vector<int64_t> off = cache.Read<int64_t>("vlm/offsets").data;
  if (static_cast<int64_t>(off.size()) != shard.demos + 1 || off.front() != 0 || off.back() != shard.observations) {
    throw Error(cache.path() + ": vlm/offsets hold " + std::to_string(off.size()) + " entries ending at " +
                (off.empty() ? std::string("nothing") : std::to_string(off.back())) + ", the shard has " +
                std::to_string(shard.demos) + " demos and " + std::to_string(shard.observations) +
                " observations (lcagent store verify tells more)");
  }
  std::vector<int64_t> counts(off.size() - 1);
  for (std::size_t i = 0; i + 1 < off.size(); ++i) counts[i] = off[i + 1] - off[i];
  return counts;
}

}  // namespace

std::optional<ShardEmbeddings> LifelongStore::Embeddings(const ShardInfo& shard, const std::string& sha256) const {
  const Impl& s = *impl_;
  const std::string what = s.Where() + ": embeddings of shard '" + shard.path + "'";
  if (!IsSha256Hex(sha256)) throw Error(what + ": '" + sha256 + "' is not a SHA-256 in lower-case hex");
  try {
    if (shard.embedding_sha256 == sha256) {
      const H5File f = H5File::Open(shard.path);
      return ReadEmbeddingGroup(f, CountsFromOffsets(f, shard));
    }
    const std::string sidecar = SidecarPath(shard, sha256);
    std::error_code ec;
    if (!fs::exists(sidecar, ec)) return std::nullopt;
    const H5File cache = H5File::Open(sidecar);
    std::string have;
    int dim = 0;
    EmbeddingGroupInfo(cache, &have, &dim);
    if (have != sha256) return std::nullopt;  // another VLM whose sum starts with the same 8 hex digits
    return ReadEmbeddingGroup(cache, CountsFromOffsets(cache, shard));
  } catch (const Error& e) {
    throw Error(what + ": " + e.what());
  }
}

void LifelongStore::WriteEmbeddings(const ShardInfo& shard, const ShardEmbeddings& embeddings) {
  Impl& s = *impl_;
  const std::string what = s.Where() + ": WriteEmbeddings for shard '" + shard.path + "'";
  s.RequireWritable("WriteEmbeddings");
  if (!shard.error.empty()) throw Error(what + ": the shard does not open: " + shard.error);
  try {
    CheckEmbeddings(embeddings, ObservationCounts(H5File::Open(shard.path)));
  } catch (const Error& e) {
    throw Error(what + ": " + e.what());
  }
  if (embeddings.sha256 == shard.embedding_sha256) return;  // the shard holds these itself
  const std::string sidecar = SidecarPath(shard, embeddings.sha256);
  std::error_code ec;
  if (fs::exists(sidecar, ec)) {
    std::string have;
    int dim = 0;
    try {
      EmbeddingGroupInfo(H5File::Open(sidecar), &have, &dim);
    } catch (const Error&) {  // a damaged cache is replaced below
    }
    if (!have.empty() && have != embeddings.sha256) {
      throw Error(what + ": '" + sidecar + "' holds the embeddings of VLM " + have +
                  ", whose sum shares its first 8 hex digits with " + embeddings.sha256 + "; re-embed without caching");
    }
  }
  WriteWhole(sidecar, what + ": cannot write '" + sidecar + "'", [&](const std::string& tmp) {
    H5File f = H5File::Create(tmp, kFileFormat);
    WriteEmbeddingGroup(f, embeddings);
    f.SetStringAttribute("/", "shard", fs::path(shard.path).filename().string());
    f.Close();
  });
}

StoreSummary LifelongStore::Summarize() const {
  StoreSummary sum;
  for (const ShardInfo& shard : Shards()) {
    ++sum.shards;
    sum.bytes += shard.bytes;
    if (!shard.error.empty()) {
      ++sum.unreadable_shards;
      continue;
    }
    // Counted into a copy and merged whole, so a shard that fails halfway counts as unreadable only.
    StoreSummary one;
    try {
      const H5File f = H5File::Open(shard.path);
      const int64_t demos = CountDemos(f);
      for (int64_t i = 0; i < demos; ++i) {
        const std::string g = DemoGroup(i);
        const int64_t t = DemoSamples(f, i);
        const std::string task = f.GetStringAttribute(g, "task");
        ++one.demos_per_task[task];
        if (f.GetIntAttribute(g, "reward_step") > 0) ++one.solved_per_task[task];
        std::vector<uint8_t> captions = f.Read<uint8_t>(g + "/obs/captions").data;
        const std::vector<uint8_t> last = f.ReadRows<uint8_t>(g + "/next_obs/captions", t - 1, 1).data;
        captions.insert(captions.end(), last.begin(), last.end());
        if (captions.size() != static_cast<size_t>(t + 1) * kNumCaptions) {
          const std::string shape = "[" + std::to_string(t) + ", " + std::to_string(kNumCaptions) + "]";
          throw Error("'" + g + "/obs/captions' is not " + shape);
        }
        for (size_t k = 0; k < captions.size(); ++k) one.caption_observations[k % kNumCaptions] += captions[k] ? 1 : 0;
        ++one.demos;
        one.samples += t;
        one.observations += t + 1;
      }
    } catch (const Error&) {
      ++sum.unreadable_shards;
      continue;
    }
    sum.demos += one.demos;
    sum.samples += one.samples;
    sum.observations += one.observations;
    for (const auto& [task, n] : one.demos_per_task) sum.demos_per_task[task] += n;
    for (const auto& [task, n] : one.solved_per_task) sum.solved_per_task[task] += n;
    for (int c = 0; c < kNumCaptions; ++c) sum.caption_observations[c] += one.caption_observations[c];
  }
  return sum;
}

std::vector<std::string> LifelongStore::Verify() const {
  const Impl& s = *impl_;
  std::vector<std::string> problems;
  Listing listing;
  try {
    listing = s.List();
  } catch (const Error& e) {
    return {e.what()};
  }
  for (const Entry& e : listing.unknown) {
    problems.push_back(s.ShardPath(e) + ": not a shard name (NNNNNN_<key>.hdf5), a sidecar (NNNNNN_<key>" +
                       kSidecarTag + "<sha8>.hdf5) or a write in flight (.tmp)");
  }
  std::map<std::string, std::string> by_key;
  std::map<int64_t, std::string> by_number;
  const std::string expected_env_args = ShardEnvArgs(s.meta).dump();
  std::map<std::string, std::vector<int64_t>> observations;  // per shard file name, for its sidecars
  for (const Entry& e : listing.shards) {
    const std::string path = s.ShardPath(e);
    if (!by_key.emplace(e.key, e.name).second) {
      problems.push_back(path + ": key '" + e.key + "' also names " + by_key[e.key]);
    }
    if (!by_number.emplace(e.number, e.name).second) {
      problems.push_back(path + ": number " + NumberText(e.number) + " also numbers " + by_number[e.number]);
    }
    try {
      const H5File f = H5File::Open(path);
      const int64_t demos = CountDemos(f);
      if (demos == 0) problems.push_back(path + ": no demos");
      const int64_t total = f.GetIntAttribute("data", "total");
      const std::string env_args = f.GetStringAttribute("data", "env_args");
      nlohmann::json parsed = nlohmann::json::parse(env_args, nullptr, /*allow_exceptions=*/false);
      if (parsed.is_discarded() || parsed.dump() != expected_env_args) {
        problems.push_back(path + ": data attribute env_args " + env_args + " is not the store's " + expected_env_args);
      }
      int64_t samples = 0;
      std::vector<int64_t> obs;
      for (int64_t i = 0; i < demos; ++i) {
        try {
          ReadDemo(f, i, s.meta, /*with_images=*/false);  // every dataset's type and shape
          // The contents, images included (read once, here: checksums and obs/next_obs agreement).
          for (std::string& p : CheckDemoContent(f, i, s.meta)) problems.push_back(std::move(p));
          const int64_t t = DemoSamples(f, i);
          samples += t;
          obs.push_back(t + 1);
        } catch (const Error& err) {
          problems.push_back(Problem(path, err.what()));
          obs.push_back(-1);  // unknown: the embedding check below is skipped
        }
      }
      const bool all_known = std::find(obs.begin(), obs.end(), -1) == obs.end();
      if (all_known && samples != total) {
        problems.push_back(path + ": data attribute total is " + std::to_string(total) + ", but the demos hold " +
                           std::to_string(samples) + " samples");
      }
      if (all_known && HasEmbeddingGroup(f)) {
        try {
          ReadEmbeddingGroup(f, obs);
        } catch (const Error& err) {
          problems.push_back(Problem(path, err.what()));
        }
      }
      if (all_known) observations[e.name.substr(0, e.name.size() - 5)] = obs;
    } catch (const std::exception& err) {  // does not open, or data/ itself is broken
      problems.push_back(Problem(path, err.what()));
    }
  }
  for (const Entry& e : listing.sidecars) {
    const std::string path = s.ShardPath(e);
    const std::string shard = NumberText(e.number) + "_" + e.key;
    if (!by_key.count(e.key) || by_key[e.key] != shard + ".hdf5") {
      problems.push_back(path + ": a sidecar of no shard (" + shard + ".hdf5 is not in the store)");
      continue;
    }
    auto obs = observations.find(shard);
    if (obs == observations.end()) continue;  // its shard's problems are listed already
    try {
      const H5File f = H5File::Open(path);
      std::string sha;
      int dim = 0;
      EmbeddingGroupInfo(f, &sha, &dim);
      if (sha.substr(0, 8) != e.sha8) {
        problems.push_back(path + ": holds the embeddings of VLM " + sha + ", not of one whose sum starts " + e.sha8);
      }
      ReadEmbeddingGroup(f, obs->second);
    } catch (const std::exception& err) {
      problems.push_back(Problem(path, err.what()));
    }
  }
  return problems;
}

void LifelongStore::Export(const std::string& path) const {
  const Impl& s = *impl_;
  const std::vector<ShardInfo> shards = Shards();
  WriteWhole(path, s.Where() + ": cannot export to '" + path + "'", [&](const std::string& tmp) {
    H5File f = H5File::Create(tmp, kFileFormat);
    f.CreateGroup("data");
    int64_t demo = 0, total = 0;
    for (const ShardInfo& shard : shards) {
      for (const StoredEpisode& e : ReadShard(shard, /*with_images=*/true)) {
        WriteDemo(f, demo++, e, s.meta);
        total += e.actions_count();
      }
    }
    f.SetIntAttribute("data", "total", total);
    f.SetStringAttribute("data", "env_args", ShardEnvArgs(s.meta).dump());
    f.Close();
  });
}

}  // namespace lcagent::store
