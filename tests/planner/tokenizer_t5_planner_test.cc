// SentencePiece tokenizer (trained here with spm_train) and the t5 backend end to end.
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <memory>

#include "core/error.h"
#include "planner/planner_registry.h"
#include "planner/sentencepiece_tokenizer.h"
#include "planner/t5_planner.h"
#include "temp_dir.h"

namespace lcagent {
namespace {

namespace fs = std::filesystem;

// Trains a tiny T5-style SentencePiece model (pad 0, eos 1, unk 2, no bos) in a temp dir, once.
class TinySpm : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    tmp_ = std::make_unique<testing::TempDir>("TinySpm");
    dir_ = tmp_->path();
    std::ofstream corpus(dir_ / "corpus.txt");
    const char* colours[] = {"red", "green", "blue"};
    for (int rep = 0; rep < 20; ++rep) {
      for (const char* x : colours) {
        corpus << "The robot is grasping the " << x << " object\n";
        for (const char* y : colours) {
          if (x != y) corpus << "The " << x << " object is on top of the " << y << " object\n";
        }
      }
    }
    corpus.close();
    const std::string cmd = "spm_train --input=" + (dir_ / "corpus.txt").string() + " --model_prefix=" +
                            (dir_ / "spiece").string() +
                            " --vocab_size=48 --hard_vocab_limit=false --model_type=unigram --pad_id=0 --eos_id=1 --unk_id=2 --bos_id=-1"
                            " --minloglevel=2 > " + (dir_ / "spm_train.log").string() + " 2>&1";
    status_ = std::system(cmd.c_str());
  }
  static void TearDownTestSuite() { tmp_.reset(); }
  void SetUp() override {
#if defined(__SANITIZE_ADDRESS__)
    // The tokenizer refuses to load in AddressSanitizer builds (src/planner/sentencepiece_tokenizer.cc).
    GTEST_SKIP() << "SentencePiece needs RTLD_DEEPBIND, which AddressSanitizer refuses";
#endif
    ASSERT_EQ(status_, 0) << "spm_train failed, see " << (dir_ / "spm_train.log");
  }
  static std::string Model() { return (dir_ / "spiece.model").string(); }
  static std::unique_ptr<testing::TempDir> tmp_;
  static fs::path dir_;
  static int status_;
};
std::unique_ptr<testing::TempDir> TinySpm::tmp_;
fs::path TinySpm::dir_;
int TinySpm::status_ = -1;

TEST_F(TinySpm, EncodesWithEosAndDecodesBack) {
  SentencePieceTokenizer tok(Model());
  EXPECT_GT(tok.vocab_size(), 8);
  EXPECT_LE(tok.vocab_size(), 48);  // a soft limit: the corpus is tiny
  EXPECT_EQ(tok.pad_id(), 0);
  EXPECT_EQ(tok.eos_id(), 1);
  EXPECT_EQ(tok.unk_id(), 2);
  const std::string text = "The red object is on top of the blue object";
  const std::vector<int64_t> ids = tok.Encode(text);
  ASSERT_GE(ids.size(), 2u);
  EXPECT_EQ(ids.back(), 1);
  EXPECT_EQ(std::vector<int64_t>(ids.begin(), ids.end() - 1), tok.EncodeRaw(text));
  EXPECT_EQ(tok.Decode(ids), text);
  // Padding, EOS and ids past the vocabulary (T5's extra ids) are skipped.
  std::vector<int64_t> padded = ids;
  padded.insert(padded.begin(), 0);
  padded.push_back(tok.vocab_size() + 5);
  padded.push_back(0);
  EXPECT_EQ(tok.Decode(padded), text);
}

TEST_F(TinySpm, MissingOrBrokenModelFileIsNamed) {
  try {
    SentencePieceTokenizer tok((dir_ / "nope.model").string());
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("nope.model"), std::string::npos) << e.what();
  }
  std::ofstream(dir_ / "broken.model") << "not a protobuf";
  EXPECT_THROW(SentencePieceTokenizer((dir_ / "broken.model").string()), Error);
}

// A model directory from the T5 fixture (random weights, vocabulary 64) and the tiny tokenizer.
fs::path MakeModelDir(const fs::path& root, const std::string& spm) {
  const fs::path d = root / "t5model";
  fs::create_directories(d);
  const std::string fixture = std::string(LCAGENT_FIXTURE_DIR) + "/t5/";
  fs::copy_file(fixture + "config.json", d / "config.json", fs::copy_options::overwrite_existing);
  fs::copy_file(fixture + "model.safetensors", d / "model.safetensors", fs::copy_options::overwrite_existing);
  fs::copy_file(spm, d / "spiece.model", fs::copy_options::overwrite_existing);
  return d;
}

TEST_F(TinySpm, T5BackendNamesMissingModelFiles) {
  PlannerOptions o;
  o.backend = "t5";
  try {
    MakePlanner(o);
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("--model"), std::string::npos) << e.what();
  }
  const fs::path d = dir_ / "partial";
  fs::create_directories(d);
  std::ofstream(d / "config.json") << "{}";
  o.model_dir = d.string();
  try {
    MakePlanner(o);
    FAIL();
  } catch (const Error& e) {
    // Names exactly the two missing files, not the present config.json.
    EXPECT_NE(std::string(e.what()).find("lacks model.safetensors, spiece.model ("), std::string::npos) << e.what();
  }
  o.model_dir = (dir_ / "absent").string();
  EXPECT_THROW(MakePlanner(o), Error);
}

TEST_F(TinySpm, T5BackendRunsEndToEndAndRejectsGarbageOutput) {
  if (!fs::exists(std::string(LCAGENT_FIXTURE_DIR) + "/t5/model.safetensors")) GTEST_SKIP() << "no T5 fixture";
  PlannerOptions o;
  o.backend = "t5";
  o.model_dir = MakeModelDir(dir_, Model()).string();
  o.max_new_tokens = 12;
  auto planner = MakePlanner(o);
  EXPECT_EQ(planner->Backend(), "t5");
  auto* t5 = dynamic_cast<T5Planner*>(planner.get());
  ASSERT_NE(t5, nullptr);
  int n = 0;
  const std::string text = t5->Generate("The robot is grasping the red object", &n);
  EXPECT_GE(n, 1);
  EXPECT_LE(n, 12);  // bounded by max_new_tokens
  // Greedy decoding is deterministic.
  EXPECT_EQ(t5->Generate("The robot is grasping the red object"), text);
  // Random weights produce no caption: a clear error quoting the output, never an empty plan.
  try {
    planner->Plan("Stack the red object on the blue object");
    FAIL() << "random weights should not produce a plan";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("maps onto no sub-goal"), std::string::npos) << e.what();
  }
  EXPECT_THROW(planner->Plan(""), Error);
}

TEST_F(TinySpm, T5BackendRejectsATokenizerFromAnotherModel) {
  // A tokenizer whose EOS id differs from config.json's eos_token_id.
  const fs::path d = dir_ / "mismatch";
  fs::create_directories(d);
  const std::string cmd = "spm_train --input=" + (dir_ / "corpus.txt").string() + " --model_prefix=" +
                          (d / "spiece").string() +
                          " --vocab_size=30 --hard_vocab_limit=false --model_type=unigram --pad_id=3 --eos_id=2 --unk_id=0 --bos_id=1"
                          " --minloglevel=2 > /dev/null 2>&1";
  ASSERT_EQ(std::system(cmd.c_str()), 0);
  const fs::path m = MakeModelDir(d, (d / "spiece.model").string());
  PlannerOptions o;
  o.backend = "t5";
  o.model_dir = m.string();
  try {
    MakePlanner(o);
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("EOS"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace lcagent
