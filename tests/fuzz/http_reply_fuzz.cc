// Fuzz target: the body an OpenAI-compatible server sends back, through ParseCompletionBody
// (planner/http_planner.h), the HTTP planner's pure response parser, for both APIs. The API key
// (`secret`) must never appear in an error, however the body quotes it.
#include <cstdint>
#include <string>

#include "core/error.h"
#include "fuzz_common.h"
#include "planner/http_planner.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace lcagent;
  if (size == 0) return 0;
  const bool chat = data[0] & 1;
  const std::string body = fuzz::Text(data + 1, size - 1);
  const std::string secret = "sk-fuzz-secret-key";
  try {
    ParseCompletionBody(body, chat, secret);
  } catch (const Error& e) {
    fuzz::Check(std::string(e.what()).find(secret) == std::string::npos, "the key never appears in an error");
  }
  return 0;
}
