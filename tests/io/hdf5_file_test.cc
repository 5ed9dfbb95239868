#include "io/hdf5_file.h"

#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <functional>
#include <string>
#include <vector>

#include <hdf5.h>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "core/error.h"
#include "error_of.h"
#include "temp_dir.h"

namespace lcagent {
namespace {

using ::testing::ElementsAre;
using ::testing::HasSubstr;

class H5FileTest : public ::testing::Test {
 protected:
  std::string Path(const std::string& name) const { return (dir_ / name).string(); }
  const lcagent::testing::TempDir tmp_;
  const std::filesystem::path dir_ = tmp_.path();
};

using lcagent::testing::ErrorOf;

// Pseudo-random bytes (xorshift) so compression cannot hide layout mistakes.
std::vector<uint8_t> Bytes(size_t n, uint32_t seed) {
  std::vector<uint8_t> v(n);
  uint32_t x = seed * 2654435761u + 1;
  for (auto& b : v) {
    x ^= x << 13;
    x ^= x >> 17;
    x ^= x << 5;
    b = static_cast<uint8_t>(x >> 11);
  }
  return v;
}

TEST_F(H5FileTest, VlmDatasetRoundTripsWithOneCallPerDatasetAndAttributes) {
  const int64_t n = 3;
  const std::vector<uint8_t> images = Bytes(n * 2 * 128 * 128 * 3, 1);
  const std::vector<uint8_t> labels = {1, 0, 0, 1, 0, 0, 0, 0, 1,  //
                                       0, 1, 0, 0, 0, 1, 0, 0, 0,  //
                                       0, 0, 0, 0, 0, 0, 0, 0, 0};
  const std::vector<float> emb = {0.5f, -1.25f, 3.0e-8f, 1e30f, -0.0f, 7.0f};
  const std::vector<int64_t> seeds = {-1, 0, int64_t{1} << 40};
  {
    H5File f = H5File::Create(Path("vlm.h5"));
    f.Write<uint8_t>("images", {n, 2, 128, 128, 3}, images.data());
    f.Write<uint8_t>("labels", {n, 9}, labels.data());
    f.Write<float>("cache/embeddings", {3, 2}, emb.data());
    f.Write<int64_t>("seeds", {3}, seeds.data());
    f.SetIntAttribute("/", "seed", 7);
    f.SetDoublesAttribute("/", "scene", {0.2, 0.05, 0.16});
    f.SetStringAttribute("labels", "captions", "The robot is grasping the red object\n...");
    f.SetDoubleAttribute("/", "gamma", 0.8);
    f.Close();
  }
  const H5File f = H5File::Open(Path("vlm.h5"));
  EXPECT_FALSE(f.writable());
  EXPECT_THAT(f.DatasetNames(), ElementsAre("cache/embeddings", "images", "labels", "seeds"));
  const H5Array<uint8_t> im = f.Read<uint8_t>("images");
  EXPECT_THAT(im.shape, ElementsAre(3, 2, 128, 128, 3));
  EXPECT_EQ(im.data, images);
  EXPECT_EQ(f.Read<uint8_t>("labels").data, labels);
  EXPECT_EQ(f.Read<float>("cache/embeddings").data, emb);
  EXPECT_EQ(f.Read<int64_t>("seeds").data, seeds);
  EXPECT_EQ(f.Info("labels").type, H5Type::kUInt8);
  EXPECT_EQ(f.Rows("images"), 3);
  EXPECT_EQ(f.GetIntAttribute("/", "seed"), 7);
  EXPECT_DOUBLE_EQ(f.GetDoubleAttribute("/", "seed"), 7.0);  // integers read as double too
  EXPECT_THAT(f.GetDoublesAttribute("/", "scene"), ElementsAre(0.2, 0.05, 0.16));
  EXPECT_DOUBLE_EQ(f.GetDoubleAttribute("/", "gamma"), 0.8);
  EXPECT_EQ(f.GetStringAttribute("labels", "captions"), "The robot is grasping the red object\n...");
  EXPECT_THAT(f.AttributeNames("/"), ElementsAre("gamma", "scene", "seed"));
  EXPECT_TRUE(f.HasAttribute("labels", "captions"));
  EXPECT_FALSE(f.HasAttribute("labels", "nope"));

  const H5Array<uint8_t> row = f.ReadRows<uint8_t>("images", 1, 2);
  EXPECT_THAT(row.shape, ElementsAre(2, 2, 128, 128, 3));
  EXPECT_TRUE(std::equal(row.data.begin(), row.data.end(), images.begin() + 2 * 128 * 128 * 3));
  EXPECT_THAT(ErrorOf([&] { f.ReadRows<uint8_t>("images", 2, 2); }), HasSubstr("out of range"));
}

TEST_F(H5FileTest, Float64DatasetsRoundTripBitExact) {
  const std::vector<double> v = {0.1, -2.5e-300, 1e300, -0.0, 3.141592653589793, 1.0 / 3.0};
  {
    H5File f = H5File::Create(Path("d.h5"));
    f.Write<double>("data/demo_0/states", {3, 2}, v.data());
    f.AppendRows<double>("data/demo_0/states", {2}, v.data(), 1);
  }
  const H5File f = H5File::Open(Path("d.h5"));
  EXPECT_EQ(f.Info("data/demo_0/states").type, H5Type::kFloat64);
  const H5Array<double> r = f.Read<double>("data/demo_0/states");
  EXPECT_THAT(r.shape, ElementsAre(4, 2));
  EXPECT_EQ(std::vector<double>(r.data.begin(), r.data.begin() + 6), v);
  EXPECT_EQ(r.data[6], v[0]);
  EXPECT_EQ(std::signbit(r.data[3]), true);
  EXPECT_THAT(ErrorOf([&] { f.Read<float>("data/demo_0/states"); }), HasSubstr("holds float64, read as float32"));
  EXPECT_STREQ(H5TypeName(H5Type::kFloat64), "float64");
}

// Groups can be made before any dataset (to hold attributes) and listed; members are names, not paths.
TEST_F(H5FileTest, GroupsAreCreatedListedAndHoldAttributes) {
  const std::vector<uint8_t> b = {1, 2};
  {
    H5File f = H5File::Create(Path("g.h5"));
    f.CreateGroup("data");
    f.SetIntAttribute("data", "total", 0);
    f.CreateGroup("data");  // exists: left as it is
    EXPECT_EQ(f.GetIntAttribute("data", "total"), 0);
    f.Write<uint8_t>("data/demo_10/actions", {2}, b.data());
    f.Write<uint8_t>("data/demo_2/actions", {2}, b.data());
    f.CreateGroup("data/demo_2/obs/deep");
    f.SetStringAttribute("data/demo_2", "task", "Grasp the red object");
    EXPECT_THAT(ErrorOf([&] { f.CreateGroup("data/demo_2/actions"); }), HasSubstr("a dataset has that name"));
  }
  const H5File f = H5File::Open(Path("g.h5"));
  EXPECT_TRUE(f.HasGroup("/"));
  EXPECT_TRUE(f.HasGroup("data"));
  EXPECT_TRUE(f.HasGroup("data/demo_2/obs/deep"));
  EXPECT_FALSE(f.HasGroup("data/demo_2/actions"));  // a dataset
  EXPECT_FALSE(f.HasGroup("nope/deeper"));
  EXPECT_THAT(f.GroupMembers("data"), ElementsAre("demo_10", "demo_2"));
  EXPECT_THAT(f.GroupMembers("data/demo_2"), ElementsAre("actions", "obs"));
  EXPECT_THAT(f.GroupMembers("/"), ElementsAre("data"));
  EXPECT_THAT(ErrorOf([&] { f.GroupMembers("data/demo_3"); }), HasSubstr("no group 'data/demo_3'"));
  EXPECT_EQ(f.GetStringAttribute("data/demo_2", "task"), "Grasp the red object");
}

// Attributes are h5py-native: integers as integers (a full-range seed as unsigned), text as
// variable-length UTF-8 strings (h5py gives a str, not bytes).
TEST_F(H5FileTest, AttributesAreNativeIntegersAndVariableLengthUtf8) {
  const uint64_t seed = 0xF00DFACEDEADBEEFull;  // above int64's range
  {
    H5File f = H5File::Create(Path("a.h5"));
    f.SetUIntAttribute("/", "seed", seed);
    f.SetUIntAttribute("/", "small", 7);
    f.SetIntAttribute("/", "neg", -3);
    f.SetStringAttribute("/", "task", "Stack the red object on the blue object \u00e9");
    f.SetDoubleAttribute("/", "gamma", 0.8);
  }
  {
    const H5File f = H5File::Open(Path("a.h5"));
    EXPECT_EQ(f.GetUIntAttribute("/", "seed"), seed);
    EXPECT_EQ(f.GetUIntAttribute("/", "small"), 7u);
    EXPECT_EQ(f.GetIntAttribute("/", "small"), 7);
    EXPECT_THAT(ErrorOf([&] { f.GetIntAttribute("/", "seed"); }), HasSubstr("above int64's range"));
    EXPECT_THAT(ErrorOf([&] { f.GetUIntAttribute("/", "neg"); }), HasSubstr("non-negative"));
    EXPECT_THAT(ErrorOf([&] { f.GetUIntAttribute("/", "task"); }), HasSubstr("not an integer"));
    EXPECT_EQ(f.AttributeKind("/", "seed"), H5AttributeKind::kUnsignedInteger);
    EXPECT_EQ(f.AttributeKind("/", "neg"), H5AttributeKind::kSignedInteger);
    EXPECT_EQ(f.AttributeKind("/", "task"), H5AttributeKind::kString);
    EXPECT_EQ(f.AttributeKind("/", "gamma"), H5AttributeKind::kFloat);
    EXPECT_THAT(ErrorOf([&] { f.AttributeKind("/", "none"); }), HasSubstr("does not exist"));
    EXPECT_EQ(f.GetStringAttribute("/", "task"), "Stack the red object on the blue object \u00e9");
  }

  // The stored types themselves, through the C API (what h5py looks at); H5File has closed the file.
  const hid_t file = H5Fopen(Path("a.h5").c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  ASSERT_GE(file, 0);
  const hid_t attr = H5Aopen_by_name(file, "/", "task", H5P_DEFAULT, H5P_DEFAULT);
  const hid_t type = H5Aget_type(attr);
  EXPECT_EQ(H5Tget_class(type), H5T_STRING);
  EXPECT_GT(H5Tis_variable_str(type), 0);
  EXPECT_EQ(H5Tget_cset(type), H5T_CSET_UTF8);
  H5Tclose(type);
  H5Aclose(attr);
  const hid_t seed_attr = H5Aopen_by_name(file, "/", "seed", H5P_DEFAULT, H5P_DEFAULT);
  const hid_t seed_type = H5Aget_type(seed_attr);
  EXPECT_EQ(H5Tget_class(seed_type), H5T_INTEGER);
  EXPECT_EQ(H5Tget_sign(seed_type), H5T_SGN_NONE);
  EXPECT_EQ(H5Tget_size(seed_type), 8u);
  H5Tclose(seed_type);
  H5Aclose(seed_attr);
  H5Fclose(file);
}

// The 1.10 format stores many small datasets in far fewer bytes; the price: a file whose writer
// died before closing it does not open (its superblock still says "open for writing").
TEST_F(H5FileTest, Format110IsSmallerForSmallDatasetsAndNeedsAClose) {
  const std::vector<float> row = {1, 2, 3, 4, 5, 6, 7, 8};
  for (const bool v110 : {false, true}) {
    H5File f = H5File::Create(Path(v110 ? "new.h5" : "old.h5"), {v110});
    for (int d = 0; d < 100; ++d) f.Write<float>("data/demo_" + std::to_string(d) + "/x", {2, 4}, row.data());
    f.SetIntAttribute("data", "total", 100);
  }
  const auto old_bytes = std::filesystem::file_size(Path("old.h5")), new_bytes = std::filesystem::file_size(Path("new.h5"));
  std::printf("[ bytes    ] 100 tiny datasets: %ju (default format), %ju (1.10 format)\n",
              static_cast<uintmax_t>(old_bytes), static_cast<uintmax_t>(new_bytes));
  EXPECT_LT(new_bytes * 2, old_bytes);
  const H5File f = H5File::Open(Path("new.h5"));
  EXPECT_THAT(f.Read<float>("data/demo_99/x").data, ::testing::ElementsAreArray(row));
  EXPECT_EQ(f.GetIntAttribute("data", "total"), 100);

  const pid_t child = fork();
  ASSERT_GE(child, 0);
  if (child == 0) {
    H5File g = H5File::Create(Path("died.h5"), {true});
    g.Write<float>("x", {2, 4}, row.data());
    g.Flush();
    _exit(0);  // no Close
  }
  int status = 0;
  ASSERT_EQ(waitpid(child, &status, 0), child);
  EXPECT_THAT(ErrorOf([&] { H5File::Open(Path("died.h5")); }), HasSubstr("cannot open read-only"));
}

TEST_F(H5FileTest, DataIsCompressed) {
  const std::vector<uint8_t> zeros(64 * 128 * 128 * 3, 0);
  H5File f = H5File::Create(Path("z.h5"));
  f.Write<uint8_t>("images", {64, 128, 128, 3}, zeros.data());
  f.Close();
  EXPECT_LT(std::filesystem::file_size(Path("z.h5")), zeros.size() / 50) << "gzip should shrink a flat 3 MB array";
}

TEST_F(H5FileTest, AppendFlushReopenAppend) {
  const std::vector<float> a = {1, 2, 3, 4, 5, 6};  // 2 rows of [3]
  const std::vector<float> b = {7, 8, 9};
  const std::vector<int64_t> ep = {10, 11};
  {
    H5File f = H5File::Create(Path("buf.h5"));
    f.AppendRows<float>("episodes/state", {3}, a.data(), 2);
    f.AppendRows<int64_t>("episodes/id", {}, ep.data(), 2);
    f.Flush();
    // A second handle on a flushed file would be refused by HDF5's file lock, so check by reopening after close.
    EXPECT_EQ(f.Rows("episodes/state"), 2);
  }
  {
    H5File f = H5File::OpenReadWrite(Path("buf.h5"));
    f.AppendRows<float>("episodes/state", {3}, b.data(), 1);
    f.AppendRows<float>("episodes/state", {3}, nullptr, 0);  // no-op
    EXPECT_THAT(ErrorOf([&] { f.AppendRows<float>("episodes/state", {4}, b.data(), 1); }),
                HasSubstr("rows of shape [4] to dataset 'episodes/state' of float32 [3, 3]"));
    EXPECT_THAT(ErrorOf([&] { f.AppendRows<uint8_t>("episodes/id", {}, nullptr, 1); }), HasSubstr("int64"));
  }
  const H5File f = H5File::Open(Path("buf.h5"));
  const H5Array<float> s = f.Read<float>("episodes/state");
  EXPECT_THAT(s.shape, ElementsAre(3, 3));
  EXPECT_THAT(s.data, ElementsAre(1, 2, 3, 4, 5, 6, 7, 8, 9));
  EXPECT_THAT(f.Read<int64_t>("episodes/id").data, ElementsAre(10, 11));
}

TEST_F(H5FileTest, FlushedRowsSurviveAWriterThatDiesWithoutClosing) {
  const std::vector<int64_t> rows = {1, 2, 3};
  const std::vector<uint8_t> images = Bytes(4 * 2 * 16 * 16 * 3, 8);
  const pid_t child = fork();
  ASSERT_GE(child, 0);
  if (child == 0) {
    try {
      H5File f = H5File::Create(Path("crash.h5"));
      f.AppendRows<int64_t>("steps", {}, rows.data(), 3);
      f.AppendRows<uint8_t>("images", {2, 16, 16, 3}, images.data(), 4);
      f.SetIntAttribute("/", "round", 2);
      f.Flush();
      _exit(0);  // inside f's scope: no destructor, no H5Fclose, as if killed right after the flush
    } catch (...) {
      _exit(1);
    }
  }
  int status = 0;
  ASSERT_EQ(waitpid(child, &status, 0), child);
  ASSERT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0);
  const H5File f = H5File::Open(Path("crash.h5"));
  EXPECT_THAT(f.Read<int64_t>("steps").data, ElementsAre(1, 2, 3));
  EXPECT_EQ(f.Read<uint8_t>("images").data, images);
  EXPECT_EQ(f.GetIntAttribute("/", "round"), 2);
}

TEST_F(H5FileTest, WrittenDatasetCanBeAppendedToAndReplaced) {
  const std::vector<uint8_t> two = {1, 2, 3, 4};
  H5File f = H5File::Create(Path("w.h5"));
  f.Write<uint8_t>("x", {2, 2}, two.data());
  f.AppendRows<uint8_t>("x", {2}, two.data(), 2);
  EXPECT_THAT(f.Read<uint8_t>("x").data, ElementsAre(1, 2, 3, 4, 1, 2, 3, 4));
  f.Write<uint8_t>("x", {1, 2}, two.data());
  EXPECT_THAT(f.Read<uint8_t>("x").shape, ElementsAre(1, 2));
  f.Write<uint8_t>("empty", {0, 9}, nullptr);
  EXPECT_THAT(f.Read<uint8_t>("empty").shape, ElementsAre(0, 9));
}

TEST_F(H5FileTest, MissingDatasetAndWrongTypeAreNamed) {
  const std::vector<float> v = {1};
  H5File f = H5File::Create(Path("m.h5"));
  f.Write<float>("images", {1}, v.data());
  const std::string msg = ErrorOf([&] { f.Read<uint8_t>("labels"); });
  EXPECT_THAT(msg, HasSubstr("no dataset 'labels'"));
  EXPECT_THAT(msg, HasSubstr(Path("m.h5")));
  EXPECT_THAT(msg, HasSubstr("datasets: images"));
  EXPECT_THAT(ErrorOf([&] { f.Read<uint8_t>("images"); }), HasSubstr("holds float32, read as uint8"));
  EXPECT_THAT(ErrorOf([&] { f.GetIntAttribute("/", "seed"); }), HasSubstr("attribute 'seed' of '/' does not exist"));
  EXPECT_THAT(ErrorOf([&] { f.SetIntAttribute("nope", "seed", 1); }), HasSubstr("no object 'nope'"));
}

TEST_F(H5FileTest, ReadOnlyFileRefusesWrites) {
  H5File::Create(Path("r.h5")).Close();
  H5File f = H5File::Open(Path("r.h5"));
  const std::vector<uint8_t> v = {1};
  EXPECT_THAT(ErrorOf([&] { f.Write<uint8_t>("a", {1}, v.data()); }), HasSubstr("OpenReadWrite"));
}

TEST_F(H5FileTest, TruncatedCorruptAndMissingFilesGiveClearErrors) {
  {
    H5File f = H5File::Create(Path("good.h5"));
    const std::vector<uint8_t> data = Bytes(200000, 3);
    f.Write<uint8_t>("images", {200000}, data.data());
  }
  std::filesystem::copy_file(Path("good.h5"), Path("cut.h5"));
  std::filesystem::resize_file(Path("cut.h5"), std::filesystem::file_size(Path("good.h5")) / 2);
  std::string msg = ErrorOf([&] { H5File::Open(Path("cut.h5")); });
  EXPECT_THAT(msg, HasSubstr(Path("cut.h5")));
  EXPECT_THAT(msg, HasSubstr("truncated"));
  std::printf("[ message  ] %s\n", msg.c_str());

  std::ofstream(Path("text.h5")) << "this is not an HDF5 file at all";
  msg = ErrorOf([&] { H5File::Open(Path("text.h5")); });
  EXPECT_THAT(msg, HasSubstr(Path("text.h5")));
  EXPECT_THAT(msg, HasSubstr("not an HDF5 file"));

  msg = ErrorOf([&] { H5File::Open(Path("absent.h5")); });
  EXPECT_THAT(msg, HasSubstr("does not exist"));
  msg = ErrorOf([&] { H5File::Create(Path("no/dir/x.h5")); });
  EXPECT_THAT(msg, HasSubstr("does not exist"));
  EXPECT_THAT(msg, HasSubstr(Path("no/dir/x.h5")));
}

TEST_F(H5FileTest, CorruptChunkFailsTheReadNamingTheDataset) {
  std::vector<float> data(100000);
  const std::vector<uint8_t> noise = Bytes(data.size(), 5);
  for (size_t i = 0; i < data.size(); ++i) data[i] = noise[i] / 7.0f;  // poorly compressible: chunks fill the file
  {
    H5File f = H5File::Create(Path("c.h5"));
    f.Write<float>("values", {100000}, data.data());
  }
  // Overwrite the middle of the file (inside the compressed chunks) with garbage.
  const auto size = std::filesystem::file_size(Path("c.h5"));
  {
    std::fstream io(Path("c.h5"), std::ios::in | std::ios::out | std::ios::binary);
    io.seekp(static_cast<std::streamoff>(size * 3 / 4));
    const std::vector<uint8_t> junk = Bytes(64, 9);
    io.write(reinterpret_cast<const char*>(junk.data()), static_cast<std::streamsize>(junk.size()));
  }
  const H5File f = H5File::Open(Path("c.h5"));
  const std::string msg = ErrorOf([&] { f.Read<float>("values"); });
  EXPECT_THAT(msg, HasSubstr("reading dataset 'values' failed"));
  std::printf("[ message  ] %s\n", msg.c_str());
}

// A dataset's shape is a header field: a file can claim 10^12 rows and hold none of them (the
// extent grown, no chunk written; HDF5 would read zeros). Every reader sizes its buffer from
// Info's shape, so Info refuses a shape its stored bytes cannot hold (H5MaxDatasetBytes) before
// anyone allocates it: naming the dataset, the claim and what the file holds.
TEST_F(H5FileTest, ADatasetClaimingRowsItDoesNotHoldIsRefusedBeforeReading) {
  {
    H5File f = H5File::Create(Path("claims.h5"));
    const std::vector<float> rows(2 * 9, 0.5f);
    f.Write<float>("labels", {2, 9}, rows.data());
    f.Close();
  }
  {
    const hid_t file = H5Fopen(Path("claims.h5").c_str(), H5F_ACC_RDWR, H5P_DEFAULT);
    const hid_t ds = H5Dopen2(file, "labels", H5P_DEFAULT);
    const hsize_t dims[2] = {hsize_t{1} << 40, 9};  // every H5File dataset has unlimited rows
    ASSERT_GE(H5Dset_extent(ds, dims), 0);
    H5Dclose(ds);
    H5Fclose(file);
  }
  const H5File f = H5File::Open(Path("claims.h5"));
  for (const std::function<void()>& read : std::vector<std::function<void()>>{
           [&] { f.Info("labels"); }, [&] { f.Read<float>("labels"); }, [&] { f.ReadRows<float>("labels", 0, 2); }}) {
    const std::string msg = ErrorOf(read);
    EXPECT_THAT(msg, HasSubstr("dataset 'labels' claims shape [1099511627776, 9]"));
    EXPECT_THAT(msg, HasSubstr("damaged or crafted"));
  }
  // What a file holds may be far smaller than its data (compression), never 1000 times smaller.
  EXPECT_EQ(H5MaxDatasetBytes(0), std::uint64_t{1} << 20);
  EXPECT_EQ(H5MaxDatasetBytes(1000), 1032000 + (std::uint64_t{1} << 20));
}

}  // namespace
}  // namespace lcagent
