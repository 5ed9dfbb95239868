// Fuzz target: a lifelong store's description, store.json, through LifelongStore::OpenReadOnly
// (a reader: `store info`, extraction) and OpenForAppend with the fuzz store's meta (a writer,
// which must refuse another setup naming the field). The store is a scratch directory in memory
// with an empty shards/.
#include <cstdint>
#include <filesystem>

#include "fuzz_common.h"
#include "store/lifelong_store.h"
#include "store_fixture.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace lcagent;
  const std::string dir = fuzz::ScratchDir() + "/store";
  std::filesystem::create_directories(dir + "/shards");
  fuzz::WriteFile(dir + "/store.json", data, size);
  fuzz::Refusing([&] {
    const store::LifelongStore s = store::LifelongStore::OpenReadOnly(dir);
    fuzz::Check(s.meta().physics_size >= 1, "an opened store has a usable meta");
    fuzz::Check(s.Shards().empty(), "no shards");
  });
  fuzz::Refusing([&] { store::LifelongStore::OpenForAppend(dir, fuzz::StoreMeta()); });
  return 0;
}
