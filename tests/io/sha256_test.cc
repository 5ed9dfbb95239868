#include "io/sha256.h"

#include <string>

#include <gtest/gtest.h>

#include "core/error.h"

namespace lcagent {
namespace {

TEST(Sha256Test, KnownVectors) {
  EXPECT_EQ(Sha256Hex("", 0), "e3b0c44298fc1c149afbf4c8996fb92427ae41e4649b934ca495991b7852b855");
  EXPECT_EQ(Sha256Hex("abc", 3), "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad");
  const std::string two_blocks = "abcdbcdecdefdefgefghfghighijhijkijkljklmklmnlmnomnopnopq";  // 56 bytes: padding spills
  EXPECT_EQ(Sha256Hex(two_blocks.data(), two_blocks.size()),
            "248d6a61d20638b8e5c026930c3e6039a33ce45964ff2167f6ecedd419db06c1");
}

TEST(Sha256Test, FixtureFileMatchesItsPublishedSum) {
  EXPECT_EQ(Sha256File(std::string(LCAGENT_FIXTURE_DIR) + "/clip/config.json"),
            "a8ce3d52278e8655ada1595be8e961bc74e3c12cf82005b58943929be71a74b2");
  EXPECT_THROW(Sha256File("/nonexistent/file"), Error);
}

}  // namespace
}  // namespace lcagent
