// Text tokenizers of the VLM: one interface, two kinds (word-level for the from-scratch model,
// OpenAI CLIP byte-level BPE for CLIP weights). Torch-free; rows of ids feed the text encoder.
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

namespace lcagent::vlm {

// Maps text to token ids. Implementations are immutable after construction, so one instance may
// be shared by concurrent readers.
class Tokenizer {
 public:
  virtual ~Tokenizer() = default;
  // Ids of one text: [sot] + body + [eot], not padded; throws lcagent::Error on text it cannot encode.
  virtual std::vector<std::int64_t> Encode(std::string_view text) const = 0;
  // Registry name of the kind: "word" or "clip_bpe".
  virtual std::string Kind() const = 0;
  // Number of ids (embedding rows the text encoder needs).
  virtual std::int64_t VocabSize() const = 0;
  // Start-of-text id.
  virtual std::int64_t SotId() const = 0;
  // End-of-text id (the text encoder pools at its position).
  virtual std::int64_t EotId() const = 0;
  // Padding id after the end token.
  virtual std::int64_t PadId() const = 0;
  // Saves what Load needs into `dir` under FileName(); a no-op for files a user supplies.
  virtual void Save(const std::string& dir) const = 0;
  // Name of the vocabulary file inside a model directory.
  virtual std::string FileName() const = 0;

  // Encode() padded with PadId() to `context_length`; longer texts throw, or with `truncate` keep
  // the first context_length ids with the last set to EotId() (as clip.tokenize(truncate=True)).
  std::vector<std::int64_t> EncodeRow(std::string_view text, int context_length, bool truncate = false) const;
};

// Loads a tokenizer of `kind` ("word" or "clip_bpe") from its vocabulary file; throws
// lcagent::Error naming the kind and the file.
std::unique_ptr<Tokenizer> LoadTokenizer(const std::string& kind, const std::string& path);

}  // namespace lcagent::vlm
