#include "vlm/word_tokenizer.h"

#include <fstream>
#include <set>

#include "core/error.h"
#include "core/files.h"
#include "core/text.h"

namespace lcagent::vlm {
namespace {

const char* const kSpecial[] = {"<pad>", "<|startoftext|>", "<|endoftext|>"};

}  // namespace

WordTokenizer::WordTokenizer(std::vector<std::string> tokens, std::string source)
    : tokens_(std::move(tokens)), source_(std::move(source)) {
  for (std::size_t i = 0; i < tokens_.size(); ++i) {
    if (!ids_.emplace(tokens_[i], static_cast<std::int64_t>(i)).second) {
      throw Error("word vocabulary " + source_ + ": token '" + tokens_[i] + "' appears twice");
    }
  }
}

std::vector<std::string> WordTokenizer::Words(std::string_view text) {
  std::string t = Trim(ToLower(text));
  if (!t.empty() && t.back() == '.') t.pop_back();
  return SplitWords(t);
}

WordTokenizer WordTokenizer::FromTexts(const std::vector<std::string>& texts) {
  std::set<std::string> words;
  for (const std::string& text : texts)
    for (std::string& w : Words(text)) words.insert(std::move(w));
  std::vector<std::string> tokens(std::begin(kSpecial), std::end(kSpecial));
  for (const std::string& w : words) {
    for (const char* s : kSpecial)
      if (w == s) throw Error("word vocabulary: the text word '" + w + "' collides with a special token");
    tokens.push_back(w);
  }
  return WordTokenizer(std::move(tokens), "built from " + std::to_string(texts.size()) + " texts");
}

WordTokenizer WordTokenizer::Load(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw Error("word vocabulary '" + path + "': cannot open (a model directory must contain vocab.txt)");
  std::vector<std::string> tokens;
  std::string line;
  while (std::getline(in, line)) {
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line.empty()) throw Error("word vocabulary '" + path + "': empty line " + std::to_string(tokens.size() + 1));
    tokens.push_back(line);
  }
  for (int i = 0; i < 3; ++i) {
    if (static_cast<int>(tokens.size()) <= i || tokens[i] != kSpecial[i]) {
      throw Error("word vocabulary '" + path + "': line " + std::to_string(i + 1) + " must be " + kSpecial[i] +
                  " (not a vocabulary written by lcagent vlm-train?)");
    }
  }
  return WordTokenizer(std::move(tokens), "'" + path + "'");
}

std::vector<std::int64_t> WordTokenizer::Encode(std::string_view text) const {
  std::vector<std::int64_t> ids = {SotId()};
  for (const std::string& w : Words(text)) {
    auto it = ids_.find(w);
    if (it == ids_.end() || it->second < 3) {
      throw Error("word tokenizer: the word '" + w + "' in \"" + std::string(text) + "\" is not in the vocabulary (" +
                  source_ + ", " + std::to_string(tokens_.size() - 3) +
                  " words); the VLM was trained only on the caption grammar");
    }
    ids.push_back(it->second);
  }
  ids.push_back(EotId());
  return ids;
}

void WordTokenizer::Save(const std::string& dir) const {
  const std::string path = dir + "/" + FileName();
  std::string text;
  for (const std::string& t : tokens_) text += t + '\n';
  try {
    WriteTextFile(path, text);
  } catch (const Error& e) {
    throw Error(std::string("word vocabulary: ") + e.what());
  }
}

}  // namespace lcagent::vlm
