// Fuzz target: a lifelong store's embedding cache of another VLM (a sidecar, vlm/ alone) through
// LifelongStore::Embeddings and Verify (store/lifelong_store.h). The store is a scratch directory
// in memory holding one sound shard without embeddings (written at start by the store's own
// writer); its sidecar for the fuzz VLM's SHA-256 is the input's bytes when the first byte is
// even, else a valid sidecar (written at start by WriteEmbeddings) edited by the recipe in the
// rest of the input (hdf5_recipe.h). Embeddings that are served must fit the shard (one row per
// observation); Verify never throws.
#include <cstdint>

#include <fstream>
#include <iterator>

#include "fuzz_common.h"
#include "hdf5_recipe.h"
#include "store/lifelong_store.h"
#include "store_fixture.h"

namespace {

std::vector<uint8_t> g_base;  // a valid sidecar of the store's shard
std::string g_sidecar;        // where the store looks for it

std::string StoreDir() { return lcagent::fuzz::ScratchDir() + "/store"; }

}  // namespace

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  using namespace lcagent;
  store::LifelongStore s = store::LifelongStore::OpenForAppend(StoreDir(), fuzz::StoreMeta());
  s.Append({fuzz::StoreEpisode(1, 2, 0), fuzz::StoreEpisode(2, 3, 0)}, "fuzz", "");
  const store::ShardInfo shard = s.Shards().at(0);
  store::ShardEmbeddings e;
  e.dim = 4;
  e.sha256 = fuzz::kStoreSha;
  e.offsets = {0, 3, 7};  // demos of 2 and 3 actions: 3 + 4 observations
  e.rows.assign(7 * 4, 0.25f);
  s.WriteEmbeddings(shard, e);
  g_sidecar = shard.path.substr(0, shard.path.size() - 5) + ".vlm-" + fuzz::kStoreSha.substr(0, 8) + ".hdf5";
  std::ifstream in(g_sidecar, std::ios::binary);
  g_base.assign(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace lcagent;
  if (size == 0) return 0;
  if (data[0] % 2 == 0) {
    fuzz::WriteFile(g_sidecar, data + 1, size - 1);
  } else {
    fuzz::WriteFile(g_sidecar, g_base.data(), g_base.size());
    FuzzedDataProvider recipe(data + 1, size - 1);
    static const fuzz::Hdf5Names names{{"vlm/embeddings", "vlm/offsets"}, {"/", "vlm", "vlm/embeddings"}, {"sha256", "shard"}};
    fuzz::ApplyHdf5Recipe(g_sidecar, recipe, names);
  }
  const store::LifelongStore s = store::LifelongStore::OpenReadOnly(StoreDir());
  const store::ShardInfo shard = s.Shards().at(0);
  fuzz::Refusing([&] {
    if (const std::optional<store::ShardEmbeddings> e = s.Embeddings(shard, fuzz::kStoreSha)) {
      fuzz::Check(e->sha256 == fuzz::kStoreSha, "only the asked VLM's embeddings are served");
      fuzz::Check(e->dim > 0 && e->rows.size() == static_cast<size_t>(shard.observations) * e->dim &&
                      e->offsets.size() == static_cast<size_t>(shard.demos) + 1,
                  "served embeddings have one row per observation of the shard");
    }
  });
  fuzz::Must("Verify reports, never throws", [&] { s.Verify(); });
  return 0;
}
