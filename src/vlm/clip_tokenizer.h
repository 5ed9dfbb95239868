// OpenAI CLIP's byte-level BPE tokenizer (clip/simple_tokenizer.py), loaded from the merges file a
// user supplies with CLIP weights (bpe_simple_vocab_16e6.txt.gz, read with zlib).
//
// Pipeline, as the reference: HTML-unescape twice -> strip -> collapse whitespace -> lower-case ->
// split with <|startoftext|>|<|endoftext|>|'s|'t|'re|'ve|'m|'ll|'d|\p{L}+|\p{N}|[^\s\p{L}\p{N}]+
// -> bytes to the byte-level alphabet -> BPE by merge rank with </w> on each word's last symbol.
// Ids: [49406 sot] + body + [49407 eot]; vocabulary 49408; pad 0.
// Known gaps versus the Python reference (none hit by captions or the fixture): ftfy repairs are
// not applied (input must already be clean NFC UTF-8); html.unescape knows numeric references and
// the common named entities only; Unicode letter/number classes and lower-casing cover Latin,
// Greek, Cyrillic, common Asian scripts and digits, not every Unicode block.
#pragma once

#include <string>
#include <unordered_map>
#include <vector>

#include "vlm/tokenizer.h"

namespace lcagent::vlm {

// The CLIP BPE tokenizer. Immutable after Load (no BPE cache), hence safe for concurrent readers.
class ClipTokenizer : public Tokenizer {
 public:
  // Reads the gzip'd merges file; throws lcagent::Error naming the path when it is missing,
  // not gzip, or has too few merges.
  static ClipTokenizer Load(const std::string& merges_gz_path);

  std::vector<std::int64_t> Encode(std::string_view text) const override;
  std::string Kind() const override { return "clip_bpe"; }
  std::int64_t VocabSize() const override { return static_cast<std::int64_t>(vocab_.size()); }
  std::int64_t SotId() const override { return sot_; }
  std::int64_t EotId() const override { return eot_; }
  std::int64_t PadId() const override { return 0; }
  // Copies the merges file into `dir` (the model directory then carries its own tokenizer).
  void Save(const std::string& dir) const override;
  std::string FileName() const override { return "bpe_simple_vocab_16e6.txt.gz"; }

  // The BPE token strings of the body of `text` (byte-level alphabet, e.g. "cafÃ©</w>").
  std::vector<std::string> BpeTokens(std::string_view text) const;
  // SimpleTokenizer.decode: body ids back to text, "</w>" as a space.
  std::string Decode(const std::vector<std::int64_t>& ids) const;

 private:
  ClipTokenizer() = default;
  std::vector<std::string> Bpe(const std::string& word) const;  // word in the byte-level alphabet

  std::string path_;
  std::vector<std::string> byte_encoder_;                  // byte -> UTF-8 of its alphabet symbol
  std::unordered_map<std::string, int> byte_decoder_;      // alphabet symbol -> byte
  std::unordered_map<std::string, int> ranks_;             // "first second" -> merge rank
  std::vector<std::string> vocab_;                         // id -> token string
  std::unordered_map<std::string, std::int64_t> encoder_;  // token string -> id
  std::int64_t sot_ = 0, eot_ = 0;
};

}  // namespace lcagent::vlm
