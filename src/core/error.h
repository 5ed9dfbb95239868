// Error type of lcagent: every library failure throws one with context (what, where, how to fix).
#pragma once

#include <stdexcept>
#include <string>

namespace lcagent {

// A failure a user can act on; the message names the problem and, where possible, the fix.
class Error : public std::runtime_error {
 public:
  explicit Error(const std::string& what) : std::runtime_error(what) {}
};

}  // namespace lcagent
