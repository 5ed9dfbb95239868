// The robomimic layout of one shard file (the table in lifelong_store.h): writing, reading and
// checking one demo and the vlm/ embedding group. Shared by the store's shards, its sidecar
// caches (vlm/ alone) and Export (data/ alone), so the three cannot drift apart.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "io/hdf5_file.h"
#include "store/lifelong_store.h"

namespace lcagent::store {

// "data/demo_<index>".
std::string DemoGroup(int64_t index);

// Checks one episode's sizes and values against the meta (T >= 1 actions; T + 1 observation rows,
// captions 0/1, physics rows of P, images of every camera or none as the meta says, embeddings of
// (T + 1) x embed_dim or none, reward_step in [0, T]); throws lcagent::Error "<what>: <field> ...".
void CheckEpisode(const StoredEpisode& e, const StoreMeta& meta, const std::string& what);

// Writes `e` (already checked) as data/demo_<index>: its attributes and every dataset but the
// embeddings (those go to vlm/, for all demos at once).
void WriteDemo(H5File& f, int64_t index, const StoredEpisode& e, const StoreMeta& meta);

// Number of demos under data/; throws unless data/ holds exactly demo_0 .. demo_{n-1}.
int64_t CountDemos(const H5File& f);

// T (num_samples) of data/demo_<index>; throws if missing or < 1.
int64_t DemoSamples(const H5File& f, int64_t index);

// Reads data/demo_<index>, checking every dataset's type and shape against num_samples and the
// meta; throws lcagent::Error naming the dataset. Images only `with_images` (and when stored);
// no embeddings (ReadEmbeddingGroup).
StoredEpisode ReadDemo(const H5File& f, int64_t index, const StoreMeta& meta, bool with_images);

// Problems of data/demo_<index> that ReadDemo's shape checks let through: dones not 1 at the last
// step only, rewards that disagree with reward_step, next_obs rows that are not obs shifted by one,
// captions other than 0/1. Each a line naming the dataset. Reads the data (checksums checked).
std::vector<std::string> CheckDemoContent(const H5File& f, int64_t index, const StoreMeta& meta);

// Writes vlm/embeddings (attr sha256) and vlm/offsets.
void WriteEmbeddingGroup(H5File& f, const ShardEmbeddings& e);

// Whether the file has vlm/embeddings.
bool HasEmbeddingGroup(const H5File& f);

// The sha256 attribute and row width of vlm/embeddings, without reading the rows.
void EmbeddingGroupInfo(const H5File& f, std::string* sha256, int* dim);

// Reads vlm/, checking the offsets against `observations` (T + 1 of each demo, in order), the rows
// against the offsets, and the sha256 attribute's form; throws lcagent::Error naming the dataset.
ShardEmbeddings ReadEmbeddingGroup(const H5File& f, const std::vector<int64_t>& observations);

// Checks `embeddings` as ReadEmbeddingGroup checks a file's (before writing them); throws.
void CheckEmbeddings(const ShardEmbeddings& embeddings, const std::vector<int64_t>& observations);

// Whether `text` is a SHA-256 in lower-case hex (64 characters).
bool IsSha256Hex(const std::string& text);

}  // namespace lcagent::store
