#include "vlm/tokenizer.h"

#include "core/error.h"
#include "vlm/clip_tokenizer.h"
#include "vlm/word_tokenizer.h"

namespace lcagent::vlm {

std::vector<std::int64_t> Tokenizer::EncodeRow(std::string_view text, int context_length, bool truncate) const {
  std::vector<std::int64_t> ids = Encode(text);
  if (static_cast<int>(ids.size()) > context_length) {
    if (!truncate) {
      throw Error("tokenizer: \"" + std::string(text) + "\" has " + std::to_string(ids.size()) +
                  " tokens, more than the context length " + std::to_string(context_length));
    }
    ids.resize(static_cast<std::size_t>(context_length));
    ids.back() = EotId();
  }
  ids.resize(static_cast<std::size_t>(context_length), PadId());
  return ids;
}

namespace {

struct TokenizerKind {
  const char* name;
  std::unique_ptr<Tokenizer> (*load)(const std::string& path);
};

// The registry of tokenizer kinds.
const TokenizerKind kKinds[] = {
    {"word", [](const std::string& p) -> std::unique_ptr<Tokenizer> {
       return std::make_unique<WordTokenizer>(WordTokenizer::Load(p));
     }},
    {"clip_bpe", [](const std::string& p) -> std::unique_ptr<Tokenizer> {
       return std::make_unique<ClipTokenizer>(ClipTokenizer::Load(p));
     }},
};

}  // namespace

std::unique_ptr<Tokenizer> LoadTokenizer(const std::string& kind, const std::string& path) {
  for (const TokenizerKind& k : kKinds)
    if (kind == k.name) return k.load(path);
  throw Error("tokenizer: unknown kind '" + kind + "' (known: word, clip_bpe)");
}

}  // namespace lcagent::vlm
