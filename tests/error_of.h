// Test helper shared by every test binary: the message of the lcagent::Error a call throws.
#pragma once

#include <functional>
#include <string>

#include "core/error.h"

namespace lcagent::testing {

// The what() of the lcagent::Error that f() throws; "" when f returns (any other exception
// propagates), so EXPECT_THAT(ErrorOf(...), HasSubstr(...)) also fails when nothing is thrown.
inline std::string ErrorOf(const std::function<void()>& f) {
  try {
    f();
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

}  // namespace lcagent::testing
