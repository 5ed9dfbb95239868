#include "vlm/vlm_dataset.h"

#include <fstream>

#include <hdf5.h>

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <torch/torch.h>

#include "core/error.h"
#include "io/hdf5_file.h"
#include "vlm/synthetic_data.h"
#include "temp_dir.h"

namespace lcagent::vlm {
namespace {

using ::testing::HasSubstr;
using lcagent::testing::TempDir;

std::string LoadError(const std::string& path) {
  try {
    LoadVlmDataset(path);
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

TEST(VlmDatasetTest, WriteReadRoundTripWithAttributesAndLimit) {
  const TempDir tmp;
  const std::string path = tmp / "vlm_rt.h5";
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
}

// States (/states, float32) round-trip with the samples; a file without them loads without them.
TEST(VlmDatasetTest, StatesRoundTripAndAreOptional) {
  const TempDir tmp;
  const std::string path = tmp / "vlm_states.h5";
  const VlmDataset d = SyntheticSquares(6, 16, 4);
  {
    VlmDatasetWriter w(path, d.captions, 2, 16, 16, {}, 6);
    w.Append(d.images.slice(0, 0, 4), d.labels.slice(0, 0, 4), d.states.slice(0, 0, 4));
    std::vector<uint8_t> labels(6);
    for (int c = 0; c < 6; ++c) labels[c] = d.labels[4][c].item<uint8_t>();
    const torch::Tensor row = d.states[4].contiguous();
    w.Append(d.images[4].contiguous().data_ptr<uint8_t>(), labels, row.data_ptr<float>());
    w.Append(d.images.slice(0, 5, 6), d.labels.slice(0, 5, 6), d.states.slice(0, 5, 6));
    // The writer holds states: a sample without one, or states of the wrong width, are refused.
    EXPECT_THROW(w.Append(d.images.slice(0, 0, 1), d.labels.slice(0, 0, 1)), Error);
    EXPECT_THROW(w.Append(d.images.slice(0, 0, 1), d.labels.slice(0, 0, 1), torch::zeros({1, 5})), Error);
    EXPECT_EQ(w.size(), 6);
  }
  const VlmDataset r = LoadVlmDataset(path);
  ASSERT_TRUE(r.has_states());
  EXPECT_TRUE(torch::equal(r.states, d.states));
  EXPECT_TRUE(torch::equal(LoadVlmDataset(path, 2).states, d.states.slice(0, 0, 2)));
  EXPECT_TRUE(torch::equal(r.Subset({5, 1}).states, d.states.index_select(0, torch::tensor({5, 1}))));
  const VlmDataset first = r.First(4);
  EXPECT_EQ(first.size(), 4);
  EXPECT_TRUE(torch::equal(first.images, d.images.slice(0, 0, 4)));
  EXPECT_TRUE(torch::equal(first.labels, d.labels.slice(0, 0, 4)));
  EXPECT_TRUE(torch::equal(first.states, d.states.slice(0, 0, 4)));
  EXPECT_EQ(r.First(100).size(), 6);

  const std::string plain = tmp / "vlm_no_states.h5";
  {
    VlmDatasetWriter w(plain, d.captions, 2, 16, 16);
    EXPECT_THROW(w.Append(d.images.slice(0, 0, 1), d.labels.slice(0, 0, 1), d.states.slice(0, 0, 1)), Error);
    w.Append(d.images.slice(0, 0, 2), d.labels.slice(0, 0, 2));
  }
  EXPECT_FALSE(LoadVlmDataset(plain).has_states());
  // A /states that is not float32 (here uint8, written by another tool) is named in the error.
  {
    const hid_t f = H5Fopen(plain.c_str(), H5F_ACC_RDWR, H5P_DEFAULT);
    ASSERT_GE(f, 0);
    const hsize_t dims[2] = {2, 6};
    const hid_t space = H5Screate_simple(2, dims, nullptr);
    const hid_t ds = H5Dcreate2(f, "states", H5T_STD_U8LE, space, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
    const std::vector<uint8_t> zeros(12, 0);
    H5Dwrite(ds, H5T_NATIVE_UINT8, H5S_ALL, H5S_ALL, H5P_DEFAULT, zeros.data());
    H5Dclose(ds);
    H5Sclose(space);
    H5Fclose(f);
  }
  EXPECT_THAT(LoadError(plain), HasSubstr("'/states' must be float32"));
}

TEST(VlmDatasetTest, EmptyMissingAndForeignFilesAreClearErrors) {
  const TempDir tmp;
  const std::string dir = tmp.path();
  { VlmDatasetWriter w(dir + "/vlm_empty.h5", {"a caption"}, 2, 16, 16); }
  EXPECT_THAT(LoadError(dir + "/vlm_empty.h5"), HasSubstr("empty"));
  EXPECT_THAT(LoadError(dir + "/does_not_exist.h5"), HasSubstr("cannot open"));
  std::ofstream(dir + "/vlm_text.h5") << "not hdf5";
  EXPECT_THAT(LoadError(dir + "/vlm_text.h5"), HasSubstr("not an HDF5 file"));
}

// A dataset is outside input: a label other than 0/1 (a 2 written over a valid file's labels)
// would train on a target the loss does not expect; the reader refuses it, naming the file. With a
// limit that leaves the bad row out, the rest still loads.
TEST(VlmDatasetTest, LabelsOutOfRangeAreRefused) {
  const TempDir tmp;
  const std::string path = tmp / "vlm_labels.h5";
  {
    VlmDatasetWriter w(path, {"a", "b"}, 1, 4, 4);
    std::vector<uint8_t> px(4 * 4 * 3, 7);
    w.Append(px.data(), {1, 0});
    w.Append(px.data(), {0, 1});
    w.Close();
  }
  {
    H5File f = H5File::OpenReadWrite(path);
    const std::vector<uint8_t> labels = {1, 0, 0, 2};
    f.Write<uint8_t>("labels", {2, 2}, labels.data());
    f.Close();
  }
  const std::string msg = LoadError(path);
  EXPECT_THAT(msg, HasSubstr("VLM dataset '" + path + "'"));
  EXPECT_THAT(msg, HasSubstr("labels must be 0 or 1"));
  EXPECT_EQ(LoadVlmDataset(path, 1).size(), 1);
}

TEST(VlmDatasetTest, WriterRejectsMismatchedSamples) {
  const TempDir tmp;
  const std::string path = tmp / "vlm_bad.h5";
  VlmDatasetWriter w(path, {"a", "b"}, 2, 16, 16);
  EXPECT_THROW(w.Append(torch::zeros({1, 2, 8, 8, 3}, torch::kUInt8), torch::zeros({1, 2}, torch::kUInt8)), Error);
  std::vector<uint8_t> px(2 * 16 * 16 * 3);
  EXPECT_THROW(w.Append(px.data(), {1, 0, 1}), Error);
  w.Close();
}

}  // namespace
}  // namespace lcagent::vlm
