// A cursor over the words of one text for the recursive-descent instruction parsers (core
// ParseTask and the template planner); its errors quote the text and add the parser's own help.
#pragma once

#include <cstddef>
#include <string>
#include <string_view>
#include <vector>

namespace lcagent {

// Reads a word list left to right; Fail throws lcagent::Error(prefix + why + suffix).
class WordCursor {
 public:
  // `words` are already folded by the parser's vocabulary reader.
  WordCursor(std::vector<std::string> words, std::string error_prefix, std::string error_suffix);

  // True when every word has been read.
  bool Done() const { return i_ >= w_.size(); }
  // True when the word `offset` places ahead is `word`.
  bool Peek(std::string_view word, size_t offset = 0) const;
  // The next word; call only when !Done().
  const std::string& Current() const { return w_[i_]; }
  // Reads `word` if it is next.
  bool Accept(std::string_view word);
  // Reads `word` or fails with "expected '<word>' <where>".
  void Expect(std::string_view word);
  // "before '<next word>'" or "at the end", for error messages.
  std::string Where() const;
  // Where the cursor is, to Rewind to after a failed attempt.
  size_t Position() const { return i_; }
  // Goes back to a Position().
  void Rewind(size_t position) { i_ = position; }
  // Throws the parser's error for `why`.
  [[noreturn]] void Fail(const std::string& why) const;

 private:
  std::vector<std::string> w_;
  std::string prefix_, suffix_;
  size_t i_ = 0;
};

}  // namespace lcagent
