#include "planner/http_planner.h"

#include <httplib.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <condition_variable>
#include <cstdlib>
#include <mutex>
#include <thread>

#include <nlohmann/json.hpp>

#include "core/error.h"
#include "planner/plan_parser.h"

namespace lcagent {
namespace {

bool EndsWith(const std::string& s, const std::string& suffix) {
  return s.size() >= suffix.size() && s.compare(s.size() - suffix.size(), suffix.size(), suffix) == 0;
}

// At most `n` characters of a response body, for error messages.
std::string Snippet(const std::string& body, size_t n = 200) {
  std::string s = body.substr(0, n);
  std::replace(s.begin(), s.end(), '\n', ' ');
  return body.size() > n ? s + "..." : s;
}

// Removes every occurrence of the key from text a server sent back (some echo the request). Applied
// before Snippet cuts the text: a key straddling the cut would otherwise show its first part.
std::string Redact(std::string text, const std::string& key) {
  if (key.empty()) return text;
  for (size_t at = text.find(key); at != std::string::npos; at = text.find(key, at)) text.replace(at, key.size(), "***");
  return text;
}

std::string DescribeError(httplib::Error e) {
  switch (e) {
    case httplib::Error::Connection: return "cannot connect (is the server running?)";
    case httplib::Error::ConnectionTimeout: return "connection timed out";
    case httplib::Error::Read: return "no complete response in time (read timed out or the connection dropped)";
    case httplib::Error::Write: return "sending the request failed";
    case httplib::Error::SSLConnection: return "TLS handshake failed";
    case httplib::Error::SSLServerVerification: return "the server's TLS certificate did not verify";
    default: return "transport error " + httplib::to_string(e);
  }
}

std::string Seconds(double s) {
  char buf[32];
  std::snprintf(buf, sizeof(buf), "%g", s);
  return buf;
}

void SetTimeout(httplib::Client& c, double seconds) {
  const auto us = std::chrono::microseconds(static_cast<int64_t>(seconds * 1e6));
  c.set_connection_timeout(us);
  c.set_read_timeout(us);
  c.set_write_timeout(us);
}

// Ends the client's request once `seconds` have passed: httplib's timeouts bound each read, not the
// response, so a server that sends a byte a second would otherwise hold a plan for ever. stop() is
// httplib's way to end a request from another thread (it shuts the socket the request reads).
class Deadline {
 public:
  Deadline(httplib::Client& client, double seconds)
      : thread_([this, &client, seconds] {
          std::unique_lock<std::mutex> lock(mu_);
          if (!cv_.wait_for(lock, std::chrono::duration<double>(seconds), [this] { return done_; })) {
            expired_ = true;
            client.stop();
          }
        }) {}
  ~Deadline() {
    {
      std::lock_guard<std::mutex> lock(mu_);
      done_ = true;
    }
    cv_.notify_all();
    thread_.join();
  }
  bool Expired() {
    std::lock_guard<std::mutex> lock(mu_);
    return expired_;
  }

 private:
  std::mutex mu_;
  std::condition_variable cv_;
  bool done_ = false;
  bool expired_ = false;
  std::thread thread_;  // last: it starts once the members it reads exist
};

}  // namespace

std::string ParseCompletionBody(const std::string& body, bool chat, const std::string& secret) {
  nlohmann::json parsed;
  try {
    parsed = nlohmann::json::parse(body);
  } catch (const nlohmann::json::exception&) {
    throw Error("the response is not JSON: \"" + Snippet(Redact(body, secret)) + "\"");
  }
  try {
    const nlohmann::json& choice = parsed.at("choices").at(0);
    return chat ? choice.at("message").at("content").get<std::string>() : choice.at("text").get<std::string>();
  } catch (const nlohmann::json::exception&) {
    throw Error(std::string("the response has no ") + (chat ? "choices[0].message.content" : "choices[0].text") +
                " string: \"" + Snippet(Redact(body, secret)) + "\"");
  }
}

HttpEndpoint ResolveEndpoint(const std::string& url, const std::string& api) {
  const size_t sep = url.find("://");
  const std::string scheme = sep == std::string::npos ? "" : url.substr(0, sep);
  if (scheme != "http" && scheme != "https") {
    throw Error("http planner: URL '" + url + "' must start with http:// or https://, e.g. http://127.0.0.1:8080/v1");
  }
  if (api != "completions" && api != "chat") {
    throw Error("http planner: api '" + api + "' is neither 'completions' nor 'chat'");
  }
  const size_t path_at = url.find('/', sep + 3);
  HttpEndpoint e;
  e.scheme_host_port = url.substr(0, path_at);
  if (e.scheme_host_port.size() <= sep + 3) throw Error("http planner: URL '" + url + "' has no host");
  std::string path = path_at == std::string::npos ? "" : url.substr(path_at);
  while (!path.empty() && path.back() == '/') path.pop_back();
  if (!EndsWith(path, "/completions")) path += api == "chat" ? "/chat/completions" : "/completions";
  e.path = path;
  return e;
}

HttpPlanner::HttpPlanner(const PlannerOptions& options) : options_(options) {
  endpoint_ = ResolveEndpoint(options.url, options.api);
  if (!(options.timeout_s > 0)) throw Error("http planner: timeout_s must be positive");
  if (options.retries < 0 || options.retries > 10) throw Error("http planner: retries must be in 0..10");
  if (options.max_new_tokens <= 0) throw Error("http planner: max_new_tokens must be positive");
  prompt_ = LoadPromptTemplate(options.prompt_path);
}

std::string HttpPlanner::Model() const {
  return (options_.api_model.empty() ? std::string("default") : options_.api_model) + "@" +
         endpoint_.scheme_host_port + endpoint_.path;
}

std::string HttpPlanner::Complete(const std::string& prompt) {
  const bool chat = EndsWith(endpoint_.path, "/chat/completions");
  nlohmann::json req = {{"max_tokens", options_.max_new_tokens},
                        {"temperature", 0},
                        {"stop", {"\nTask:", "\n\n"}}};
  if (!options_.api_model.empty()) req["model"] = options_.api_model;
  if (chat) {
    req["messages"] = nlohmann::json::array({{{"role", "user"}, {"content", prompt}}});
  } else {
    req["prompt"] = prompt;
  }
  const char* key_env = options_.api_key_env.empty() ? nullptr : std::getenv(options_.api_key_env.c_str());
  const std::string key = key_env ? key_env : "";
  httplib::Headers headers;
  if (!key.empty()) headers.emplace("Authorization", "Bearer " + key);

  const std::string where = "http planner: POST " + endpoint_.scheme_host_port + endpoint_.path;
  const int attempts = 1 + options_.retries;
  std::string last;
  for (int attempt = 0; attempt < attempts; ++attempt) {
    if (attempt > 0) {
      std::this_thread::sleep_for(std::chrono::milliseconds(std::min(2000, 200 << (attempt - 1))));
    }
    httplib::Client client(endpoint_.scheme_host_port);
    SetTimeout(client, options_.timeout_s);
    httplib::Request request;
    request.method = "POST";
    request.path = endpoint_.path;
    request.headers = headers;
    request.headers.emplace("Content-Type", "application/json");
    request.body = req.dump();
    std::string body;
    bool too_large = false;
    request.content_receiver = [&](const char* data, size_t n, uint64_t, uint64_t) {
      if (body.size() + n > kMaxResponseBytes) return !(too_large = true);
      body.append(data, n);
      return true;
    };
    bool expired = false;
    httplib::Result res = [&] {
      Deadline deadline(client, options_.timeout_s);
      httplib::Result r = client.send(request);
      expired = deadline.Expired();
      return r;
    }();
    if (too_large) {
      throw Error(where + ": the response is larger than " + std::to_string(kMaxResponseBytes >> 20) +
                  " MiB, far more than a plan; check --url and --api");
    }
    if (!res) {
      last = expired ? "no complete response in time (" + Seconds(options_.timeout_s) + " s for the whole response)"
                     : DescribeError(res.error());
      continue;  // transport failures and timeouts are retried
    }
    if (res->status == 429 || res->status >= 500) {
      last = "HTTP " + std::to_string(res->status) + ": " + Snippet(Redact(body, key));
      continue;
    }
    if (res->status != 200) {
      throw Error(where + ": HTTP " + std::to_string(res->status) + ": " + Snippet(Redact(body, key)) +
                  (res->status == 401 || res->status == 403
                       ? " (set the API key in $" + options_.api_key_env + ")"
                       : res->status == 404 ? " (check --url and --api)" : ""));
    }
    try {
      return ParseCompletionBody(body, chat, key);
    } catch (const Error& e) {
      throw Error(where + ": " + e.what());
    }
  }
  throw Error(where + ": " + last + " after " + std::to_string(attempts) + " attempt" + (attempts > 1 ? "s" : "") +
              " (timeout " + Seconds(options_.timeout_s) + " s each); check that the server runs and --url");
}

PlanResult HttpPlanner::Plan(const std::string& instruction) {
  CheckInstruction(instruction);
  PlanResult r;
  r.raw_text = Complete(RenderPrompt(prompt_, instruction));
  const ParsedPlan parsed = ParsePlanText(r.raw_text);
  r.subgoals = parsed.Subgoals();
  r.unmapped = parsed.Unmapped();
  r.backend = Backend();
  r.model = Model();
  if (r.subgoals.empty()) {
    throw Error("http planner: the reply of " + Model() + " maps onto no sub-goal: \"" + Snippet(r.raw_text, 300) +
                "\"; try another model, or --planner template");
  }
  return r;
}

std::unique_ptr<Planner> MakeHttpPlanner(const PlannerOptions& options) { return std::make_unique<HttpPlanner>(options); }

}  // namespace lcagent
