// Crafted lifelong stores: a store is outside input (copied between machines, damaged, or made to
// attack). Counts a shard or store.json claims must never size an allocation on their own: a
// reader checks them against datasets that hold that much, and refuses what disagrees by name.
#include <hdf5.h>

#include <filesystem>
#include <string>
#include <vector>

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "core/error.h"
#include "core/files.h"
#include "error_of.h"
#include "io/hdf5_file.h"
#include "store/lifelong_store.h"
#include "store/store_data.h"
#include "temp_dir.h"

namespace lcagent::store {
namespace {

using lcagent::testing::ErrorOf;
using lcagent::testing::TestEpisode;
using lcagent::testing::TestMeta;
using ::testing::Contains;
using ::testing::HasSubstr;

// A store with one shard of two episodes (2 and 3 actions), with images; returns the shard's path.
std::string OneShard(const std::string& dir) {
  const StoreMeta meta = TestMeta(true, 8);
  LifelongStore::OpenForAppend(dir, meta).Append({TestEpisode(1, 2, meta), TestEpisode(2, 3, meta)}, "k", "");
  return dir + "/shards/000000_k.hdf5";
}

// A demo whose num_samples disagrees with its datasets (2^30 claimed, 3 stored): ReadShard names
// the first dataset that does not hold that many rows; Verify lists the shard; nothing of 2^30
// rows is allocated (the shapes are compared before any read).
TEST(CraftedShardTest, AShardWhoseCountsDisagreeWithItsDatasetsIsRefusedNamingTheDataset) {
  const lcagent::testing::TempDir tmp;
  const std::string shard = OneShard(tmp / "store");
  {
    H5File f = H5File::OpenReadWrite(shard);
    f.SetIntAttribute("data/demo_1", "num_samples", int64_t{1} << 30);
    f.Close();
  }
  const LifelongStore store = LifelongStore::OpenReadOnly(tmp / "store");
  const std::vector<ShardInfo> shards = store.Shards();
  ASSERT_EQ(shards.size(), 1u);
  for (bool images : {false, true}) {
    EXPECT_THAT(ErrorOf([&] { store.ReadShard(shards[0], images); }),
                HasSubstr("'data/demo_1/rewards' is float32 [3], expected float32 [1073741824]"));
  }
  EXPECT_THAT(store.Verify(), Contains(HasSubstr("'data/demo_1/rewards' is float32 [3]")));
}

// The same claim made consistent by growing every dataset's extent to 2^30 rows without writing
// them (HDF5 would read zeros): each dataset's shape now agrees, but none holds its rows, and the
// readers refuse it before allocating (H5File::Info, io/hdf5_file.h).
TEST(CraftedShardTest, AShardClaimingRowsItDoesNotHoldIsRefusedBeforeAllocating) {
  const lcagent::testing::TempDir tmp;
  const std::string shard = OneShard(tmp / "store");
  const int64_t rows = int64_t{1} << 30;
  {
    H5File f = H5File::OpenReadWrite(shard);
    f.SetIntAttribute("data/demo_0", "num_samples", rows);
    const std::vector<std::string> names = f.DatasetNames();
    f.Close();
    const hid_t file = H5Fopen(shard.c_str(), H5F_ACC_RDWR, H5P_DEFAULT);
    for (const std::string& name : names) {
      if (name.rfind("data/demo_0/", 0) != 0 || name == "data/demo_0/final_state") continue;
      const hid_t ds = H5Dopen2(file, name.c_str(), H5P_DEFAULT);
      const hid_t space = H5Dget_space(ds);
      std::vector<hsize_t> dims(static_cast<size_t>(H5Sget_simple_extent_ndims(space)));
      H5Sget_simple_extent_dims(space, dims.data(), nullptr);
      dims[0] = static_cast<hsize_t>(rows);
      ASSERT_GE(H5Dset_extent(ds, dims.data()), 0) << name;
      H5Sclose(space);
      H5Dclose(ds);
    }
    H5Fclose(file);
  }
  const LifelongStore store = LifelongStore::OpenReadOnly(tmp / "store");
  const ShardInfo info = store.Shards().at(0);
  for (bool images : {false, true}) {
    const std::string msg = ErrorOf([&] { store.ReadShard(info, images); });
    EXPECT_THAT(msg, HasSubstr("claims shape [1073741824"));
    EXPECT_THAT(msg, HasSubstr("damaged or crafted"));
  }
  EXPECT_THAT(store.Verify(), Contains(HasSubstr("claims shape [1073741824")));
  EXPECT_NO_THROW(store.Summarize());
}

// store.json is outside input too: an image size of 100000 x 100000 passes the meta's own checks
// (sizes >= 1), so a reader must not size the images' buffer from it before the datasets agree.
TEST(CraftedShardTest, AStoreJsonClaimingHugeImagesCannotSizeAnAllocation) {
  const lcagent::testing::TempDir tmp;
  OneShard(tmp / "store");
  nlohmann::json meta = ReadJsonFile(tmp / "store/store.json");
  meta["image_height"] = meta["image_width"] = 100000;
  WriteTextFile(tmp / "store/store.json", meta.dump(2));
  const LifelongStore store = LifelongStore::OpenReadOnly(tmp / "store");
  EXPECT_THAT(ErrorOf([&] { store.ReadShard(store.Shards().at(0), /*with_images=*/true); }),
              HasSubstr("expected uint8 [2, 100000, 100000, 3]"));
}

// Found by reading store.json's sizes as the fuzz target does: they went through get<int>, so a
// float (1e30) was a cast with undefined behaviour and 7.0 passed as 7; each is now refused by key.
TEST(CraftedShardTest, AStoreJsonWithSizesThatAreNotWholeNumbersIsRefusedNamingTheKey) {
  const lcagent::testing::TempDir tmp;
  OneShard(tmp / "store");
  const nlohmann::json good = ReadJsonFile(tmp / "store/store.json");
  for (const char* key : {"physics_size", "image_height", "image_width"}) {
    for (const nlohmann::json& bad : {nlohmann::json(1e30), nlohmann::json(7.0), nlohmann::json(-1), nlohmann::json(int64_t{1} << 40)}) {
      nlohmann::json meta = good;
      meta[key] = bad;
      WriteTextFile(tmp / "store/store.json", meta.dump(2));
      EXPECT_THAT(ErrorOf([&] { LifelongStore::OpenReadOnly(tmp / "store"); }),
                  HasSubstr(std::string(key) + " must be a whole number"))
          << key << " = " << bad.dump();
    }
  }
}

}  // namespace
}  // namespace lcagent::store
