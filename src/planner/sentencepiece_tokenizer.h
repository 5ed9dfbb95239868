// SentencePiece tokenizer (Debian's libsentencepiece, loaded privately through a shim: see
// sentencepiece_shim/sentencepiece_shim.cc) with the T5 conventions: encode appends EOS, decode
// drops padding, EOS and ids past the SentencePiece vocabulary (T5's extra ids).
#pragma once

#include <cstdint>
#include <memory>
#include <mutex>
#include <string>
#include <string_view>
#include <vector>

namespace lcagent {

// One loaded spiece.model. Thread-safe (calls are serialised).
class SentencePieceTokenizer {
 public:
  // Loads `model_path`; throws lcagent::Error naming the file (or the shim) on failure.
  explicit SentencePieceTokenizer(const std::string& model_path);
  ~SentencePieceTokenizer();
  SentencePieceTokenizer(const SentencePieceTokenizer&) = delete;
  SentencePieceTokenizer& operator=(const SentencePieceTokenizer&) = delete;

  // Token ids of `text`, without EOS.
  std::vector<int64_t> EncodeRaw(std::string_view text) const;
  // Token ids of `text` followed by EOS (what T5 expects as encoder input).
  std::vector<int64_t> Encode(std::string_view text) const;
  // Text of ids, skipping pad, EOS and ids >= vocab_size().
  std::string Decode(const std::vector<int64_t>& ids) const;

  // Number of SentencePiece pieces.
  int vocab_size() const { return vocab_size_; }
  // End-of-sequence id (1 in T5's spiece.model).
  int eos_id() const { return eos_id_; }
  // Padding id (0 in T5's spiece.model; -1 if none).
  int pad_id() const { return pad_id_; }
  // Unknown-piece id.
  int unk_id() const { return unk_id_; }
  // The model file.
  const std::string& path() const { return path_; }

 private:
  std::string path_;
  void* handle_ = nullptr;
  mutable std::mutex mu_;
  int vocab_size_ = 0, eos_id_ = -1, pad_id_ = -1, unk_id_ = -1;
};

// Where the shim library is looked up: $LCAGENT_SENTENCEPIECE_SHIM, then next to the running
// executable, then the build tree's copy.
std::string SentencePieceShimPath();

}  // namespace lcagent
