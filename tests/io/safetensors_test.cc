#include "io/safetensors.h"

#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <string>
#include <vector>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "core/error.h"
#include "temp_dir.h"

namespace lcagent {
namespace {

using ::testing::HasSubstr;

// Builds a raw safetensors image from a header string and a data section (for malformed files).
std::vector<std::uint8_t> Raw(const std::string& header, std::size_t data_bytes) {
  std::vector<std::uint8_t> out(8 + header.size() + data_bytes, 0);
  const std::uint64_t n = header.size();
  for (int i = 0; i < 8; ++i) out[i] = static_cast<std::uint8_t>(n >> (8 * i));
  std::memcpy(out.data() + 8, header.data(), header.size());
  return out;
}

// The message of the lcagent::Error that parsing `bytes` throws ("" if none).
std::string ParseError(const std::vector<std::uint8_t>& bytes) {
  try {
    ParseSafetensors(bytes.data(), bytes.size(), "mem.safetensors");
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

TEST(SafetensorsTest, RoundTripKeepsNamesDtypesShapesBytesAndMetadata) {
  const std::vector<float> w = {1.5f, -2.0f, 3.25f, 4.0f, 5.0f, 6.0f};
  const std::vector<std::int64_t> ids = {7, -8, 9};
  const float scalar = 2.6592f;
  const std::uint8_t flags[3] = {1, 0, 1};
  const std::vector<TensorToWrite> tensors = {
      {"layer.weight", TensorDtype::kF32, {2, 3}, w.data(), w.size() * 4},
      {"ids", TensorDtype::kI64, {3}, ids.data(), ids.size() * 8},
      {"logit_scale", TensorDtype::kF32, {}, &scalar, 4},
      {"mask", TensorDtype::kBool, {3}, flags, 3},
      {"empty", TensorDtype::kF16, {0, 4}, nullptr, 0},
  };
  const std::vector<std::uint8_t> bytes = SerializeSafetensors(tensors, {{"format", "pt"}, {"seed", "3"}});
  std::uint64_t n = 0;
  std::memcpy(&n, bytes.data(), 8);
  EXPECT_EQ((8 + n) % 8, 0u) << "data must start 8-byte aligned";

  const SafetensorsFile f = ParseSafetensors(bytes.data(), bytes.size(), "mem");
  ASSERT_EQ(f.tensors.size(), 5u);
  EXPECT_EQ(f.metadata.at("format"), "pt");
  EXPECT_EQ(f.metadata.at("seed"), "3");
  const SafetensorsTensor& tw = f.At("layer.weight");
  EXPECT_EQ(tw.dtype, TensorDtype::kF32);
  EXPECT_EQ(tw.shape, (std::vector<std::int64_t>{2, 3}));
  EXPECT_EQ(std::memcmp(f.Bytes(tw), w.data(), 24), 0);
  const SafetensorsTensor& ti = f.At("ids");
  EXPECT_EQ(ti.dtype, TensorDtype::kI64);
  EXPECT_EQ(std::memcmp(f.Bytes(ti), ids.data(), 24), 0);
  const SafetensorsTensor& ts = f.At("logit_scale");
  EXPECT_TRUE(ts.shape.empty());
  EXPECT_EQ(ts.nbytes(), 4u);
  float s = 0;
  std::memcpy(&s, f.Bytes(ts), 4);
  EXPECT_EQ(s, scalar);
  EXPECT_EQ(f.At("mask").dtype, TensorDtype::kBool);
  EXPECT_EQ(f.At("empty").nbytes(), 0u);
  EXPECT_EQ(f.Find("nope"), nullptr);
  EXPECT_THROW(f.At("nope"), Error);
}

TEST(SafetensorsTest, FileRoundTripAndMissingFile) {
  const testing::TempDir tmp;
  const std::string path = tmp / "rt.safetensors";
  const std::vector<double> d = {1.0, 2.0};
  WriteSafetensors(path, {{"d", TensorDtype::kF64, {2}, d.data(), 16}});
  const SafetensorsFile f = ReadSafetensors(path);
  EXPECT_EQ(f.source, path);
  EXPECT_EQ(f.At("d").dtype, TensorDtype::kF64);
  std::remove(path.c_str());
  try {
    ReadSafetensors(path);
    FAIL() << "reading a missing file must throw";
  } catch (const Error& e) {
    EXPECT_THAT(e.what(), HasSubstr(path));
  }
}

TEST(SafetensorsTest, AllDtypesParse) {
  const char* names[] = {"F32", "F64", "F16", "BF16", "I64", "I32", "I16", "I8", "U8", "BOOL"};
  const std::size_t sizes[] = {4, 8, 2, 2, 8, 4, 2, 1, 1, 1};
  for (int i = 0; i < 10; ++i) {
    const std::string h = std::string(R"({"t":{"dtype":")") + names[i] + R"(","shape":[3],"data_offsets":[0,)" +
                          std::to_string(3 * sizes[i]) + "]}}";
    const std::vector<std::uint8_t> b = Raw(h, 3 * sizes[i]);
    const SafetensorsFile f = ParseSafetensors(b.data(), b.size(), "mem");
    EXPECT_EQ(DtypeName(f.At("t").dtype), names[i]);
    EXPECT_EQ(DtypeSize(f.At("t").dtype), sizes[i]);
  }
}

TEST(SafetensorsTest, TruncatedFilesAreRejectedWithTheReason) {
  const float x[4] = {1, 2, 3, 4};
  const std::vector<std::uint8_t> good = SerializeSafetensors({{"x", TensorDtype::kF32, {4}, x, 16}});
  std::vector<std::uint8_t> cut(good.begin(), good.end() - 4);
  EXPECT_THAT(ParseError(cut), HasSubstr("tensor 'x'"));
  EXPECT_THAT(ParseError(cut), HasSubstr("past the end"));
  std::vector<std::uint8_t> header_cut(good.begin(), good.begin() + 20);
  EXPECT_THAT(ParseError(header_cut), HasSubstr("header length"));
  EXPECT_THAT(ParseError({1, 2, 3}), HasSubstr("too short"));
  EXPECT_THAT(ParseError({1, 2, 3}), HasSubstr("mem.safetensors"));
}

TEST(SafetensorsTest, BadHeadersAreRejected) {
  EXPECT_THAT(ParseError(Raw("[1,2]   ", 0)), HasSubstr("JSON object"));
  EXPECT_THAT(ParseError(Raw("{\"a\":", 0)), HasSubstr("not valid JSON"));
  EXPECT_THAT(ParseError(Raw(R"({"a":{"dtype":"F8","shape":[1],"data_offsets":[0,1]}})", 1)),
              HasSubstr("unsupported dtype 'F8'"));
  EXPECT_THAT(ParseError(Raw(R"({"a":{"dtype":"F32","shape":[1]}})", 4)), HasSubstr("data_offsets"));
  EXPECT_THAT(ParseError(Raw(R"({"a":{"dtype":"F32","shape":[-1],"data_offsets":[0,4]}})", 4)),
              HasSubstr("non-negative"));
  EXPECT_THAT(ParseError(Raw(R"({"a":{"dtype":"F32","shape":[1],"data_offsets":[0,4],"x":1}})", 4)),
              HasSubstr("unexpected header field 'x'"));
  EXPECT_THAT(ParseError(Raw(R"({"__metadata__":{"k":3}})", 0)), HasSubstr("must be a string"));
  // A huge length field must not allocate.
  std::vector<std::uint8_t> huge(16, 0xff);
  EXPECT_THAT(ParseError(huge), HasSubstr("100 MB"));
}

TEST(SafetensorsTest, ShapeTimesDtypeMustMatchTheByteRange) {
  const std::string msg = ParseError(Raw(R"({"w":{"dtype":"F32","shape":[2,3],"data_offsets":[0,20]}})", 20));
  EXPECT_THAT(msg, HasSubstr("tensor 'w'"));
  EXPECT_THAT(msg, HasSubstr("needs 24 bytes"));
}

TEST(SafetensorsTest, OverlapsGapsAndTrailingBytesAreRejected) {
  EXPECT_THAT(ParseError(Raw(R"({"a":{"dtype":"F32","shape":[2],"data_offsets":[0,8]},)"
                             R"("b":{"dtype":"F32","shape":[2],"data_offsets":[4,12]}})",
                             12)),
              HasSubstr("overlap tensor 'a'"));
  EXPECT_THAT(ParseError(Raw(R"({"a":{"dtype":"F32","shape":[1],"data_offsets":[4,8]}})", 8)), HasSubstr("gap"));
  EXPECT_THAT(ParseError(Raw(R"({"a":{"dtype":"F32","shape":[1],"data_offsets":[0,4]}})", 8)), HasSubstr("trailing"));
}

// A weights file is outside input: what its header claims must be refused before any allocation
// of that size. A header claiming 10^12 float32 elements (4 TB) in a file of a few bytes fails on
// the data section's end, with the claimed range in the message; nothing of that size is made
// (the test would abort under the sanitizer builds' allocation limits if it were).
TEST(SafetensorsTest, AHeaderClaimingTenToTheTwelveElementsIsRefusedBeforeAllocating) {
  const std::string msg =
      ParseError(Raw(R"({"w":{"dtype":"F32","shape":[1000000,1000000],"data_offsets":[0,4000000000000]}})", 16));
  EXPECT_THAT(msg, HasSubstr("tensor 'w'"));
  EXPECT_THAT(msg, HasSubstr("run past the end of the data section (16 bytes"));
}

// A shape whose element count overflows 64 bits (2^32 x 2^32 x 2) cannot be checked against the
// byte range by multiplying: it is refused as such, naming the tensor.
TEST(SafetensorsTest, AShapeWhoseProductOverflowsSixtyFourBitsIsRefused) {
  const std::string msg =
      ParseError(Raw(R"({"w":{"dtype":"F32","shape":[4294967296,4294967296,2],"data_offsets":[0,8]}})", 8));
  EXPECT_THAT(msg, HasSubstr("tensor 'w'"));
  EXPECT_THAT(msg, HasSubstr("overflows 64 bits"));
}

// Found by the fuzz target's round trip (tests/fuzz/safetensors_fuzz.cc): the reader took a
// tensor named "" that the writer refuses, so a parsed file could not be written back.
TEST(SafetensorsTest, ATensorWithAnEmptyNameIsRefusedAsTheWriterRefusesIt) {
  EXPECT_THAT(ParseError(Raw(R"({"":{"dtype":"F32","shape":[1],"data_offsets":[0,4]}})", 4)),
              HasSubstr("a tensor has an empty name"));
}

TEST(SafetensorsTest, WriterRejectsBadTensors) {
  const float x[2] = {1, 2};
  EXPECT_THROW(SerializeSafetensors({{"x", TensorDtype::kF32, {3}, x, 8}}), Error);
  EXPECT_THROW(SerializeSafetensors({{"x", TensorDtype::kF32, {2}, x, 8}, {"x", TensorDtype::kF32, {2}, x, 8}}), Error);
  EXPECT_THROW(SerializeSafetensors({{"", TensorDtype::kF32, {2}, x, 8}}), Error);
  EXPECT_THROW(SerializeSafetensors({{"__metadata__", TensorDtype::kF32, {2}, x, 8}}), Error);
}

TEST(SafetensorsTest, ReadsTheClipFixture) {
  const SafetensorsFile f = ReadSafetensors(std::string(LCAGENT_FIXTURE_DIR) + "/clip/model.safetensors");
  EXPECT_EQ(f.tensors.size(), 62u);
  const SafetensorsTensor& ls = f.At("logit_scale");
  EXPECT_TRUE(ls.shape.empty());
  float v = 0;
  std::memcpy(&v, f.Bytes(ls), 4);
  EXPECT_NEAR(v, std::log(1 / 0.07), 1e-5);
  EXPECT_EQ(f.At("visual.conv1.weight").shape, (std::vector<std::int64_t>{64, 3, 8, 8}));
  const SafetensorsFile e = ReadSafetensors(std::string(LCAGENT_FIXTURE_DIR) + "/clip/expected.safetensors");
  EXPECT_EQ(e.At("text_tokens").dtype, TensorDtype::kI64);
  EXPECT_EQ(e.At("images").shape, (std::vector<std::int64_t>{2, 3, 32, 32}));
}

TEST(SafetensorsTest, ReadsTheT5Fixture) {
  const SafetensorsFile f = ReadSafetensors(std::string(LCAGENT_FIXTURE_DIR) + "/t5/model.safetensors");
  EXPECT_EQ(f.tensors.size(), 52u);
  EXPECT_EQ(f.At("shared.weight").shape, (std::vector<std::int64_t>{64, 32}));
  EXPECT_EQ(f.Find("encoder.embed_tokens.weight"), nullptr);
}

}  // namespace
}  // namespace lcagent
