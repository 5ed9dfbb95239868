#include "vlm/vlm_dataset.h"

#include <cstdio>
#include <fstream>

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <torch/torch.h>

#include "core/error.h"
#include "vlm/synthetic_data.h"

namespace lcagent::vlm {
namespace {

using ::testing::HasSubstr;

std::string LoadError(const std::string& path) {
  try {
    LoadVlmDataset(path);
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

TEST(VlmDatasetTest, WriteReadRoundTripWithAttributesAndLimit) {
  const std::string path = ::testing::TempDir() + "/vlm_rt.h5";
  const VlmDataset d = SyntheticSquares(7, 16, 3);
  {
    VlmDatasetWriter w(path, d.captions, 2, 16, 16, {{"seed", "42"}});
    w.Append(d.images.slice(0, 0, 5), d.labels.slice(0, 0, 5));
    w.Append(d.images[5].contiguous().data_ptr<uint8_t>(), {0, 1, 0, 0, 0, 1});
    w.Append(d.images.slice(0, 6, 7), d.labels.slice(0, 6, 7));
    EXPECT_EQ(w.size(), 7);
  }
  const VlmDataset r = LoadVlmDataset(path);
  EXPECT_EQ(r.size(), 7);
  EXPECT_EQ(r.captions, d.captions);
  EXPECT_EQ(r.attributes.at("seed"), "42");
  EXPECT_EQ(r.attributes.at("format"), "lcagent-vlm-data");
  EXPECT_TRUE(torch::equal(r.images, d.images));
  EXPECT_TRUE(torch::equal(r.labels.slice(0, 0, 5), d.labels.slice(0, 0, 5)));
  EXPECT_EQ(r.labels[5][1].item<int>(), 1);
  const VlmDataset first = LoadVlmDataset(path, 3);
  EXPECT_EQ(first.size(), 3);
  EXPECT_TRUE(torch::equal(first.images, d.images.slice(0, 0, 3)));
  std::remove(path.c_str());
}

TEST(VlmDatasetTest, EmptyMissingAndForeignFilesAreClearErrors) {
  const std::string dir = ::testing::TempDir();
  { VlmDatasetWriter w(dir + "/vlm_empty.h5", {"a caption"}, 2, 16, 16); }
  EXPECT_THAT(LoadError(dir + "/vlm_empty.h5"), HasSubstr("empty"));
  EXPECT_THAT(LoadError(dir + "/does_not_exist.h5"), HasSubstr("cannot open"));
  std::ofstream(dir + "/vlm_text.h5") << "not hdf5";
  EXPECT_THAT(LoadError(dir + "/vlm_text.h5"), HasSubstr("not an HDF5 file"));
  std::remove((dir + "/vlm_empty.h5").c_str());
  std::remove((dir + "/vlm_text.h5").c_str());
}

TEST(VlmDatasetTest, WriterRejectsMismatchedSamples) {
  const std::string path = ::testing::TempDir() + "/vlm_bad.h5";
  VlmDatasetWriter w(path, {"a", "b"}, 2, 16, 16);
  EXPECT_THROW(w.Append(torch::zeros({1, 2, 8, 8, 3}, torch::kUInt8), torch::zeros({1, 2}, torch::kUInt8)), Error);
  std::vector<uint8_t> px(2 * 16 * 16 * 3);
  EXPECT_THROW(w.Append(px.data(), {1, 0, 1}), Error);
  w.Close();
  std::remove(path.c_str());
}

}  // namespace
}  // namespace lcagent::vlm
