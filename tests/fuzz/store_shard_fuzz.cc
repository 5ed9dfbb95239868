// Fuzz target: a lifelong-store shard (HDF5, robomimic layout) as every reader of the store meets
// it: LifelongStore::Shards (the listing's counts), ReadShard with and without images, the
// shard's own embeddings, Summarize and Verify (store/lifelong_store.h). The store is a scratch
// directory in memory whose store.json is the fuzz store's (store_fixture.h); its one shard is
// the input's bytes when the first byte is even, else a valid shard (two demos with images and
// embeddings, written at start by the store itself) edited by the recipe in the rest of the input
// (hdf5_recipe.h). Verify never throws, and a shard it finds sound must read, with the counts it
// lists.
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <iterator>

#include "fuzz_common.h"
#include "hdf5_recipe.h"
#include "store/lifelong_store.h"
#include "store_fixture.h"

namespace {

std::vector<uint8_t> g_base;

std::string StoreDir() { return lcagent::fuzz::ScratchDir() + "/store"; }

lcagent::fuzz::Hdf5Names Names() {
  lcagent::fuzz::Hdf5Names n;
  n.objects = {"/", "data", "vlm", "vlm/embeddings"};
  for (const std::string demo : {"data/demo_0", "data/demo_1"}) {
    n.objects.push_back(demo);
    for (const char* d : {"actions", "rewards", "dones", "states", "final_state", "obs/state", "obs/captions",
                          "obs/front_image", "next_obs/state", "next_obs/captions", "next_obs/front_image"}) {
      n.datasets.push_back(demo + "/" + d);
    }
  }
  n.datasets.push_back("vlm/embeddings");
  n.datasets.push_back("vlm/offsets");
  n.keys = {"total", "env_args", "num_samples", "task", "seed", "run", "episode", "reward_step", "sha256"};
  return n;
}

}  // namespace

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  using namespace lcagent;
  store::LifelongStore s = store::LifelongStore::OpenForAppend(StoreDir(), fuzz::StoreMeta());
  s.Append({fuzz::StoreEpisode(1, 2, 4), fuzz::StoreEpisode(2, 3, 4)}, "base", fuzz::kStoreSha);
  const std::string path = s.Shards().at(0).path;
  std::ifstream in(path, std::ios::binary);
  g_base.assign(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
  std::filesystem::remove(path);  // the store's one shard is each input's
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace lcagent;
  if (size == 0) return 0;
  const std::string path = StoreDir() + "/shards/000000_fuzz.hdf5";
  if (data[0] % 2 == 0) {
    fuzz::WriteFile(path, data + 1, size - 1);
  } else {
    fuzz::WriteFile(path, g_base.data(), g_base.size());
    FuzzedDataProvider recipe(data + 1, size - 1);
    static const fuzz::Hdf5Names names = Names();
    fuzz::ApplyHdf5Recipe(path, recipe, names);
  }
  const store::LifelongStore s = store::LifelongStore::OpenReadOnly(StoreDir());
  const std::vector<store::ShardInfo> shards = s.Shards();  // never throws for a bad shard: it lists the error
  fuzz::Check(shards.size() == 1, "the one shard is listed");
  const store::ShardInfo& shard = shards[0];
  for (bool images : {false, true}) {
    fuzz::Refusing([&] {
      const std::vector<store::StoredEpisode> episodes = s.ReadShard(shard, images);
      fuzz::Check(static_cast<int64_t>(episodes.size()) == shard.demos, "ReadShard gives the demos listed");
    });
  }
  fuzz::Refusing([&] { s.Embeddings(shard, shard.embedding_sha256.empty() ? fuzz::kStoreSha : shard.embedding_sha256); });
  fuzz::Refusing([&] { s.Summarize(); });
  const std::vector<std::string> problems = fuzz::Must("Verify reports, never throws", [&] { return s.Verify(); });
  if (problems.empty()) {
    const std::vector<store::StoredEpisode> episodes =
        fuzz::Must("a shard Verify finds sound reads", [&] { return s.ReadShard(shard, true); });
    int64_t samples = 0;
    for (const store::StoredEpisode& e : episodes) samples += e.actions_count();
    fuzz::Check(samples == shard.samples && static_cast<int64_t>(episodes.size()) == shard.demos,
                "a sound shard holds the samples and demos it lists");
  }
  return 0;
}
