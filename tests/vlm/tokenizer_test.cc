#include <fstream>
#include <string>

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <zlib.h>
#include <nlohmann/json.hpp>

#include "core/caption.h"
#include "core/error.h"
#include "io/sha256.h"
#include "temp_dir.h"
#include "vlm/clip_tokenizer.h"
#include "vlm/word_tokenizer.h"

namespace lcagent::vlm {
namespace {

using ::testing::HasSubstr;
using lcagent::testing::TempDir;

const std::string kTokDir = std::string(LCAGENT_FIXTURE_DIR) + "/clip_tokenizer";

std::vector<std::string> CaptionTexts() {
  std::vector<std::string> t;
  for (const Caption& c : AllCaptions()) t.push_back(CaptionText(c));
  return t;
}

TEST(WordTokenizerTest, EncodesCaptionsWithSotAndEot) {
  const WordTokenizer tok = WordTokenizer::FromTexts(CaptionTexts());
  // the robot is grasping red object green blue on top of -> 11 words + 3 special.
  EXPECT_EQ(tok.VocabSize(), 14);
  const std::vector<std::int64_t> ids = tok.Encode("The red object is on top of the blue object.");
  ASSERT_EQ(ids.size(), 12u);
  EXPECT_EQ(ids.front(), tok.SotId());
  EXPECT_EQ(ids.back(), tok.EotId());
  EXPECT_EQ(tok.Token(ids[1]), "the");
  EXPECT_EQ(tok.Token(ids[2]), "red");
  EXPECT_EQ(ids, tok.Encode("the  RED object is on top of the blue object"));
  const std::vector<std::int64_t> row = tok.EncodeRow("The robot is grasping the red object", 12);
  EXPECT_EQ(row.size(), 12u);
  EXPECT_EQ(row[8], tok.EotId());
  EXPECT_EQ(row[9], tok.PadId());
}

TEST(WordTokenizerTest, OutOfVocabularyWordIsAnErrorNamingTheWord) {
  const WordTokenizer tok = WordTokenizer::FromTexts(CaptionTexts());
  try {
    tok.Encode("The robot is grasping the purple object");
    FAIL() << "an unknown word must throw";
  } catch (const Error& e) {
    EXPECT_THAT(e.what(), HasSubstr("'purple'"));
    EXPECT_THAT(e.what(), HasSubstr("not in the vocabulary"));
  }
  EXPECT_THROW(tok.Encode("<pad> red"), Error);  // special tokens are not words
  EXPECT_THROW(tok.EncodeRow("The robot is grasping the red object", 5), Error);
}

TEST(WordTokenizerTest, SaveLoadRoundTripAndBadFiles) {
  const TempDir tmp;
  const std::string dir = tmp.path();
  const WordTokenizer tok = WordTokenizer::FromTexts(CaptionTexts());
  tok.Save(dir);
  const WordTokenizer back = WordTokenizer::Load(dir + "/vocab.txt");
  EXPECT_EQ(back.VocabSize(), tok.VocabSize());
  EXPECT_EQ(back.Encode("The green object is on top of the red object"),
            tok.Encode("The green object is on top of the red object"));
  const std::string bad = dir + "/bad_vocab.txt";
  std::ofstream(bad) << "hello\nworld\n";
  EXPECT_THAT([&] {
    try {
      WordTokenizer::Load(bad);
    } catch (const Error& e) {
      return std::string(e.what());
    }
    return std::string();
  }(), HasSubstr("<pad>"));
  EXPECT_THROW(WordTokenizer::Load(dir + "/missing_vocab.txt"), Error);
  EXPECT_THROW(LoadTokenizer("sentencepiece", dir + "/vocab.txt"), Error);
  EXPECT_EQ(LoadTokenizer("word", dir + "/vocab.txt")->Kind(), "word");
}

class ClipTokenizerTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    ASSERT_EQ(Sha256File(kTokDir + "/bpe_simple_vocab_16e6.txt.gz"),
              "924691ac288e54409236115652ad4aa250f48203de50a9e4722a6ecd48d6804a")
        << "the merges fixture is not openai/CLIP's bpe_simple_vocab_16e6.txt.gz";
    tok_ = new ClipTokenizer(ClipTokenizer::Load(kTokDir + "/bpe_simple_vocab_16e6.txt.gz"));
    std::ifstream in(kTokDir + "/tokens.json");
    expected_ = new nlohmann::json(nlohmann::json::parse(in));
  }
  static void TearDownTestSuite() {
    delete tok_;
    delete expected_;
  }
  static ClipTokenizer* tok_;
  static nlohmann::json* expected_;
};
ClipTokenizer* ClipTokenizerTest::tok_ = nullptr;
nlohmann::json* ClipTokenizerTest::expected_ = nullptr;

TEST_F(ClipTokenizerTest, VocabularyAndSpecialIdsMatchTheReference) {
  EXPECT_EQ(tok_->VocabSize(), (*expected_)["vocab_size"].get<std::int64_t>());
  EXPECT_EQ(tok_->SotId(), (*expected_)["sot_id"].get<std::int64_t>());
  EXPECT_EQ(tok_->EotId(), (*expected_)["eot_id"].get<std::int64_t>());
  EXPECT_EQ(tok_->PadId(), 0);
}

TEST_F(ClipTokenizerTest, ReproducesEveryFixtureCaseExactly) {
  const int context = (*expected_)["context_length"].get<int>();
  int cases = 0, truncated = 0;
  for (const nlohmann::json& c : (*expected_)["cases"]) {
    const std::string text = c["text"].get<std::string>();
    const auto ids = c["ids"].get<std::vector<std::int64_t>>();
    EXPECT_EQ(tok_->BpeTokens(text), c["bpe_tokens"].get<std::vector<std::string>>()) << text;
    EXPECT_EQ(tok_->Encode(text), ids) << text;
    const std::vector<std::int64_t> body(ids.begin() + 1, ids.end() - 1);
    EXPECT_EQ(tok_->Decode(body), c["decoded"].get<std::string>()) << text;
    if (c.contains("clip_tokenize_context77_truncate")) {
      EXPECT_EQ(tok_->EncodeRow(text, context, true), c["clip_tokenize_context77_truncate"].get<std::vector<std::int64_t>>());
      EXPECT_THROW(tok_->EncodeRow(text, context, false), Error);
      ++truncated;
    } else {
      std::vector<std::int64_t> row = ids;
      row.resize(static_cast<std::size_t>(context), 0);
      EXPECT_EQ(tok_->EncodeRow(text, context), row) << text;
    }
    ++cases;
  }
  EXPECT_EQ(cases, 13);
  EXPECT_EQ(truncated, 1);
}

TEST_F(ClipTokenizerTest, BadMergesFilesAreClearErrors) {
  EXPECT_THROW(ClipTokenizer::Load(kTokDir + "/missing.txt.gz"), Error);
  const TempDir tmp;
  const std::string plain = tmp / "not_merges.txt";
  std::ofstream(plain) << "#version: 0.2\ni n\n";
  try {
    ClipTokenizer::Load(plain);  // zlib reads uncompressed files transparently: too few merges
    FAIL();
  } catch (const Error& e) {
    EXPECT_THAT(e.what(), HasSubstr("merges"));
  }
}

TEST_F(ClipTokenizerTest, AlteredMergesFileIsRefusedByItsSha256) {
  // The fixture's text with its first two merges swapped: well-formed, right count, wrong ids.
  gzFile in = gzopen((kTokDir + "/bpe_simple_vocab_16e6.txt.gz").c_str(), "rb");
  ASSERT_NE(in, nullptr);
  std::string text;
  char buf[1 << 16];
  for (int n; (n = gzread(in, buf, sizeof buf)) > 0;) text.append(buf, static_cast<std::size_t>(n));
  gzclose(in);
  const std::size_t a = text.find('\n') + 1, b = text.find('\n', a) + 1, c = text.find('\n', b) + 1;
  const std::string swapped = text.substr(0, a) + text.substr(b, c - b) + text.substr(a, b - a) + text.substr(c);
  const TempDir tmp;
  const std::string path = tmp / "altered_merges.txt";
  std::ofstream(path, std::ios::binary) << swapped;  // zlib reads uncompressed files transparently
  try {
    ClipTokenizer::Load(path);
    FAIL() << "an altered merges file was accepted";
  } catch (const Error& e) {
    EXPECT_THAT(e.what(), HasSubstr("SHA-256"));
    EXPECT_THAT(e.what(), HasSubstr(path));
  }
}

}  // namespace
}  // namespace lcagent::vlm
