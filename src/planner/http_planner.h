// Backend "http": an OpenAI-compatible server (llama.cpp server, vLLM, Ollama) prompted with the
// few-shot template through /v1/completions or /v1/chat/completions.
#pragma once

#include <cstddef>
#include <string>

#include "planner/planner.h"
#include "planner/planner_registry.h"
#include "planner/prompt.h"

namespace lcagent {

// A parsed base URL: scheme://host[:port][/path].
struct HttpEndpoint {
  std::string scheme_host_port;  // "http://127.0.0.1:8080"
  std::string path;              // "/v1/completions"
};

// The endpoint for `url` and `api` ("completions" or "chat"): a URL that already ends in
// /completions or /chat/completions is used as is, otherwise the API path is appended.
// Throws lcagent::Error on a URL that is not http:// or https://.
HttpEndpoint ResolveEndpoint(const std::string& url, const std::string& api);

// The most bytes a response body may have: a plan of max_new_tokens tokens is a few kilobytes, so a
// larger body is a wrong endpoint or a hostile server, refused before it fills memory.
inline constexpr std::size_t kMaxResponseBytes = std::size_t{1} << 20;

// The model's text in a response body: choices[0].text, or choices[0].message.content when `chat`.
// Throws lcagent::Error quoting the start of the body (every occurrence of `secret` shown as ***)
// on a body that is not JSON or has no such string. Pure: what the fuzz target drives.
std::string ParseCompletionBody(const std::string& body, bool chat, const std::string& secret = "");

// Planner over HTTP. Each Plan() is one POST with bounded retries: attempts = 1 + retries, each
// bounded by options.timeout_s as a whole (connecting, sending and the full response: a server that
// trickles bytes cannot hold it longer) and by kMaxResponseBytes; only timeouts, connection errors,
// 429 and 5xx are retried (with 0.2 s, 0.4 s, ... backoff, at most 2 s). https:// URLs verify the
// server's certificate against the system's CAs (OpenSSL's default paths: SSL_CERT_FILE or
// SSL_CERT_DIR point them at a private CA); there is no switch to turn verification off. The API key
// comes only from the environment variable options.api_key_env and never appears in errors or logs.
class HttpPlanner : public Planner {
 public:
  // Validates options and loads the prompt template; throws lcagent::Error.
  explicit HttpPlanner(const PlannerOptions& options);

  // Plans one instruction; throws when the server fails or its text maps onto no sub-goal.
  PlanResult Plan(const std::string& instruction) override;
  // "http".
  std::string Backend() const override { return "http"; }
  // "<api model>@<url> (<api>)".
  std::string Model() const override;

  // The model's text for a raw prompt (one POST with retries).
  std::string Complete(const std::string& prompt);

 private:
  PlannerOptions options_;
  HttpEndpoint endpoint_;
  PromptTemplate prompt_;
};

// Registry factory for "http".
std::unique_ptr<Planner> MakeHttpPlanner(const PlannerOptions& options);

}  // namespace lcagent
