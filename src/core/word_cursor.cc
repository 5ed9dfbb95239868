#include "core/word_cursor.h"

#include "core/error.h"

namespace lcagent {

WordCursor::WordCursor(std::vector<std::string> words, std::string error_prefix, std::string error_suffix)
    : w_(std::move(words)), prefix_(std::move(error_prefix)), suffix_(std::move(error_suffix)) {}

bool WordCursor::Peek(std::string_view word, size_t offset) const {
  return i_ + offset < w_.size() && w_[i_ + offset] == word;
}

bool WordCursor::Accept(std::string_view word) {
  if (!Peek(word)) return false;
  ++i_;
  return true;
}

void WordCursor::Expect(std::string_view word) {
  if (!Accept(word)) Fail("expected '" + std::string(word) + "' " + Where());
}

std::string WordCursor::Where() const {
  return Done() ? std::string("at the end") : "before '" + w_[i_] + "'";
}

void WordCursor::Fail(const std::string& why) const { throw Error(prefix_ + why + suffix_); }

}  // namespace lcagent
