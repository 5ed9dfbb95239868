// The lifelong (offline) store (paper, section 5.2 and Algorithm 1 line 4): every episode the
// agent collects, on every task, kept in one directory that outlives runs, laid out as robomimic
// lays out its datasets, so that robomimic or h5py opens every shard as it is.
//
// Directory STORE/:
//   store.json                         format, version, env_args (below); written once, at creation
//   LOCK                               flock(2)-ed by the one writer (released by the kernel on any exit)
//   shards/NNNNNN_<key>.hdf5           one robomimic file per Append (a round of a run), complete
//   shards/NNNNNN_<key>.vlm-<sha8>.hdf5  embedding caches made later by other VLM weights (sidecars)
//   *.tmp                              a write in flight; ignored by readers, removed by the next writer
//
// A shard (robomimic layout, h5py-native attribute types: integers as integers, text as UTF-8; the
// HDF5 1.10 file format, which h5py 3 and HDF5 >= 1.10 read):
//   data                      attrs total (int: samples in the shard), env_args (JSON text: the
//                             meta's, plus "lcagent_store": {"format": ..., "version": ...})
//   data/demo_i               attrs num_samples (int T), task (text), seed (int: reset seed),
//                             run (text), episode (int: index in the run's stream), reward_step (int)
//   data/demo_i/actions       float32 [T, 2]   the action points (m), cell centres of the run's grid
//   data/demo_i/rewards       float32 [T]      the sparse env reward of the episode's own task
//   data/demo_i/dones         int64   [T]      1 at the last step
//   data/demo_i/states        float64 [T, P]   physics state before action t (StackEnv::PhysicsState)
//   data/demo_i/obs/state     float32 [T, 15]  StateVector of o_t (policy/policy_net.h layout)
//   data/demo_i/obs/captions  uint8   [T, 9]   the annotator's caption truths of o_t (AllCaptions order)
//   data/demo_i/obs/<camera>_image  uint8 [T, H, W, 3]  with images on (chunked one frame, gzip)
//   data/demo_i/next_obs/...  the same keys for o_{t+1}
//   vlm/embeddings            float32 [N, D]   VLM image embedding of every observation o_0..o_T of
//                             every demo in order (N = sum over demos of T + 1), attr sha256 (text:
//                             SHA-256 of the VLM weights that made them), absent without a VLM
//   vlm/offsets               int64   [demos + 1]  first row of demo i in vlm/embeddings
//   data/demo_i/final_state   float64 [P]      physics state of o_T (next_obs of the last step)
//
// Crash safety: a shard is written whole under a .tmp name, fsync-ed, renamed into shards/ and
// the directory fsync-ed; rename is atomic, so after a kill -9 at any moment the store holds
// exactly the shards whose Append returned (plus possibly the one in flight, complete), and no
// reader ever sees a partial shard. The index is the sorted listing of shards/ (no second file to
// keep consistent with it); each shard carries its own counts. Two writers: the second one is
// refused (LOCK is held), naming the holder's pid; readers need no lock.
//
// Not torch, not the agent: plain data in and out (the agent converts its episodes).
#pragma once

#include <array>
#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "core/caption_kind.h"

namespace lcagent::store {

// The store's format name and version (store.json, and each shard's data attribute env_args).
inline constexpr const char* kStoreFormat = "lcagent-lifelong-store";
inline constexpr int kStoreVersion = 1;

// Length of the observation state vector (env/world_state.h kStateSize).
inline constexpr int kObsStateSize = 15;

// What the store is for: every shard of a store shares it; a writer with another one is refused.
struct StoreMeta {
  // robomimic's env_args: {"env_name": "lcagent-basket", "type": ..., "env_version": ...,
  // "env_kwargs": {the StackEnvConfig fields, "cameras": [...], "camera_width", "camera_height"}}.
  nlohmann::json env_args;
  int physics_size = 0;  // P: doubles per physics state (StackEnv::PhysicsState of this scene)
  std::vector<std::string> cameras;  // camera names of the stored images (when images are on)
  int image_height = 0, image_width = 0;
};

// One episode of T actions as the store keeps it (T + 1 observations o_0 .. o_T).
struct StoredEpisode {
  std::string task;       // the task text it was collected for
  uint64_t seed = 0;      // StackEnv::Reset seed
  std::string run;        // id of the run that made it
  int64_t episode = 0;    // index in that run's episode stream
  int reward_step = 0;    // actions after which its own task's env reward came; 0: none
  std::vector<std::array<float, 2>> actions;                     // [T] action points (m)
  std::vector<std::array<float, kObsStateSize>> obs_state;       // [T + 1]
  std::vector<std::array<uint8_t, kNumCaptions>> captions;       // [T + 1] annotator truths (0/1)
  std::vector<double> physics;   // [(T + 1) x P] physics states, row-major
  std::vector<uint8_t> images;   // [(T + 1) x cameras x H x W x 3] or empty (images off)
  std::vector<float> embeddings;  // [(T + 1) x embed_dim] or empty (no VLM)
  int embed_dim = 0;

  int actions_count() const { return static_cast<int>(actions.size()); }
};

// One complete shard, as listed.
struct ShardInfo {
  std::string path;        // STORE/shards/NNNNNN_<key>.hdf5 (the store's directory joined with it)
  std::string key;         // the key given to Append
  int64_t demos = 0;       // episodes
  int64_t samples = 0;     // actions (data attr total)
  int64_t observations = 0;  // sum of T + 1
  bool has_images = false;
  std::string embedding_sha256;  // of the shard's own vlm/embeddings; empty when none
  int embed_dim = 0;
  int64_t bytes = 0;       // file size
  // Why the shard does not open (truncated, corrupt), or empty; the counts above are then 0 and
  // ReadShard throws with this reason. Listing never fails on one bad shard.
  std::string error;
};

// Embeddings of every observation of one shard (vlm/embeddings, or a sidecar's).
struct ShardEmbeddings {
  std::vector<float> rows;       // [N, dim]
  std::vector<int64_t> offsets;  // [demos + 1]
  int dim = 0;
  std::string sha256;
};

// Per-store counts for `lcagent store info`.
struct StoreSummary {
  int64_t shards = 0, demos = 0, samples = 0, observations = 0, bytes = 0;  // bytes: of the shard files
  int64_t unreadable_shards = 0;  // listed but not readable (their demos are not counted; Verify says why)
  std::map<std::string, int64_t> demos_per_task;
  std::map<std::string, int64_t> solved_per_task;
  // Observations where each caption holds (annotator truth), AllCaptions order.
  std::array<int64_t, kNumCaptions> caption_observations{};
};

class LifelongStore {
 public:
  // Opens STORE for appending, creating it (with `meta`) when the directory is missing or empty.
  // Takes LOCK: a store another process appends to is refused ("store STORE is being written by
  // pid N; wait for it or use another store"). An existing store must have been made by this
  // format version and with an equal meta, or it throws lcagent::Error naming the field that
  // differs (another camera size, another env config) and the fix (another --store). Removes
  // stale *.tmp files of a killed writer.
  static LifelongStore OpenForAppend(const std::string& dir, const StoreMeta& meta);
  // Opens STORE read-only (no lock; safe beside a writer: it sees the complete shards only).
  // Throws lcagent::Error when the directory or store.json is missing or of another format/version.
  static LifelongStore OpenReadOnly(const std::string& dir);

  LifelongStore(LifelongStore&&) noexcept;
  LifelongStore& operator=(LifelongStore&&) noexcept;
  ~LifelongStore();  // releases LOCK

  const std::string& dir() const;
  const StoreMeta& meta() const;

  // Writes one shard holding `episodes` (every array's size is checked first: a mismatch throws
  // naming the episode and the field, writing nothing). `key` names it (e.g. "<run id>_r000012");
  // a shard of that key that exists already makes Append a no-op returning false (a resumed run
  // re-collects the round it lost and must not store it twice). `embedding_sha256` is the VLM's
  // (required when the episodes carry embeddings). On any I/O failure (full disk) throws naming
  // the path and the reason, removes its .tmp and leaves every earlier shard as it was.
  bool Append(const std::vector<StoredEpisode>& episodes, const std::string& key,
              const std::string& embedding_sha256);

  // The complete shards, in write order.
  std::vector<ShardInfo> Shards() const;
  // Reads one shard's episodes (with or without images; embeddings: the shard's own).
  std::vector<StoredEpisode> ReadShard(const ShardInfo& shard, bool with_images) const;
  // The embeddings of a shard made by the VLM with `sha256`: the shard's own when its sha256
  // matches, else a sidecar's; nullopt when neither exists (the caller re-embeds and may
  // WriteEmbeddings). Never returns embeddings of another sha256.
  std::optional<ShardEmbeddings> Embeddings(const ShardInfo& shard, const std::string& sha256) const;
  // Stores a sidecar cache for `shard` (crash-safe as Append); needs the store open for append.
  void WriteEmbeddings(const ShardInfo& shard, const ShardEmbeddings& embeddings);

  // Counts for `store info`.
  StoreSummary Summarize() const;
  // Re-checks every shard: opens, every dataset's shape and type against num_samples / the meta,
  // the embedding offsets and rows. Returns one line per problem (empty: the store is sound);
  // a shard that does not open (truncated, corrupt) is a problem, not an exception.
  std::vector<std::string> Verify() const;
  // Writes every demo of every shard into one robomimic .hdf5 at `path` (demo_0 .. demo_{n-1} in
  // write order, data attrs total and env_args, images if stored; the embedding caches are left
  // out). Written under a .tmp name and renamed.
  void Export(const std::string& path) const;

 private:
  struct Impl;
  explicit LifelongStore(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

}  // namespace lcagent::store
