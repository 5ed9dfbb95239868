// Word-level tokenizer of the from-scratch VLM: a closed vocabulary built from the training
// captions and saved with the model. Words outside it are an error, never a silent <unk>: the
// detector must not score a caption it cannot read.
#pragma once

#include <map>
#include <string>
#include <vector>

#include "vlm/tokenizer.h"

namespace lcagent::vlm {

// Ids: 0 <pad>, 1 <|startoftext|>, 2 <|endoftext|>, then the words in sorted order.
// Normalisation: ASCII lower-case, one trailing '.' dropped, split on whitespace.
class WordTokenizer : public Tokenizer {
 public:
  // The vocabulary of all words in `texts` (plus the three special tokens).
  static WordTokenizer FromTexts(const std::vector<std::string>& texts);
  // Reads a vocabulary file written by Save (one token per line, line number = id).
  static WordTokenizer Load(const std::string& path);

  // The words of `text` after normalisation (no special tokens).
  static std::vector<std::string> Words(std::string_view text);

  std::vector<std::int64_t> Encode(std::string_view text) const override;
  std::string Kind() const override { return "word"; }
  std::int64_t VocabSize() const override { return static_cast<std::int64_t>(tokens_.size()); }
  std::int64_t SotId() const override { return 1; }
  std::int64_t EotId() const override { return 2; }
  std::int64_t PadId() const override { return 0; }
  void Save(const std::string& dir) const override;
  std::string FileName() const override { return "vocab.txt"; }

  // Token of an id (for debugging and tests).
  const std::string& Token(std::int64_t id) const { return tokens_.at(static_cast<std::size_t>(id)); }

 private:
  explicit WordTokenizer(std::vector<std::string> tokens, std::string source);
  std::vector<std::string> tokens_;
  std::map<std::string, std::int64_t, std::less<>> ids_;
  std::string source_;  // where the vocabulary came from, for errors
};

}  // namespace lcagent::vlm
