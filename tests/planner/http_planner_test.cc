// The http backend against a local OpenAI-compatible test server on 127.0.0.1.
#include "planner/http_planner.h"

#include <httplib.h>
#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <cstdlib>
#include <functional>
#include <memory>
#include <thread>

#include <nlohmann/json.hpp>

#include "core/error.h"

namespace lcagent {
namespace {

using Handler = std::function<void(const httplib::Request&, httplib::Response&)>;

// The self-signed certificate of tests/fixtures/tls/ (for 127.0.0.1).
const std::string kTlsDir = std::string(LCAGENT_FIXTURE_DIR) + "/tls/";

// An httplib::Server on a free loopback port, running in its own thread for one test; with `tls`
// an SSLServer presenting the fixture's self-signed certificate.
class LoopbackServer {
 public:
  explicit LoopbackServer(Handler h, bool tls = false)
      : handler_(std::move(h)),
        tls_(tls),
        server_(tls ? std::make_unique<httplib::SSLServer>((kTlsDir + "loopback.crt").c_str(),
                                                           (kTlsDir + "loopback.key").c_str())
                    : std::make_unique<httplib::Server>()) {
    auto wrap = [this](const httplib::Request& req, httplib::Response& res) {
      ++requests_;
      last_body_ = req.body;
      last_auth_ = req.get_header_value("Authorization");
      handler_(req, res);
    };
    server_->Post("/v1/completions", wrap);
    server_->Post("/v1/chat/completions", wrap);
    port_ = server_->bind_to_any_port("127.0.0.1");
    thread_ = std::thread([this] { server_->listen_after_bind(); });
    for (int i = 0; i < 200 && !server_->is_running(); ++i) std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  ~LoopbackServer() {
    stopping_ = true;
    server_->stop();
    thread_.join();
  }
  std::string url() const { return std::string(tls_ ? "https" : "http") + "://127.0.0.1:" + std::to_string(port_) + "/v1"; }
  int requests() const { return requests_; }
  nlohmann::json last_request() const { return nlohmann::json::parse(last_body_); }
  const std::string& last_auth() const { return last_auth_; }
  // Sleeps up to `ms`, returning early when the server stops (keeps teardown fast).
  void Sleep(int ms) const {
    for (int i = 0; i < ms / 10 && !stopping_; ++i) std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }

 private:
  Handler handler_;
  bool tls_;
  std::unique_ptr<httplib::Server> server_;
  int port_ = 0;
  std::thread thread_;
  std::atomic<int> requests_{0};
  std::atomic<bool> stopping_{false};
  std::string last_body_, last_auth_;
};

const char* kGoodText = " The robot is grasping the red object, The red object is on top of the blue object.";

void Reply(httplib::Response& res, const nlohmann::json& j) { res.set_content(j.dump(), "application/json"); }

PlannerOptions Options(const std::string& url) {
  PlannerOptions o;
  o.backend = "http";
  o.url = url;
  o.api_model = "flan-t5-base";
  o.timeout_s = 2.0;
  o.retries = 0;
  o.api_key_env = "LCAGENT_TEST_API_KEY";
  return o;
}

TEST(HttpPlannerTest, CompletionsEndpointSendsTheFewShotPrompt) {
  LoopbackServer srv([](const httplib::Request&, httplib::Response& res) {
    Reply(res, {{"choices", {{{"text", kGoodText}}}}});
  });
  ::setenv("LCAGENT_TEST_API_KEY", "s3cret-key", 1);
  HttpPlanner p(Options(srv.url()));
  const PlanResult r = p.Plan("Stack the red object on the blue object");
  ::unsetenv("LCAGENT_TEST_API_KEY");
  EXPECT_EQ(r.subgoals, (std::vector<Caption>{GraspingCaption(Color::kRed), OnTopCaption(Color::kRed, Color::kBlue)}));
  EXPECT_EQ(r.raw_text, kGoodText);
  EXPECT_EQ(r.backend, "http");
  const nlohmann::json req = srv.last_request();
  EXPECT_EQ(req["model"], "flan-t5-base");
  EXPECT_EQ(req["temperature"], 0);
  EXPECT_EQ(req["max_tokens"], 128);
  const std::string prompt = req["prompt"];
  EXPECT_NE(prompt.find("Task: Stack the red object on the blue object\nSub-goals:"), std::string::npos);
  EXPECT_NE(prompt.find("basket"), std::string::npos);
  EXPECT_EQ(srv.last_auth(), "Bearer s3cret-key");
}

TEST(HttpPlannerTest, ChatEndpointReadsMessageContent) {
  LoopbackServer srv([](const httplib::Request&, httplib::Response& res) {
    Reply(res, {{"choices", {{{"message", {{"role", "assistant"}, {"content", "1. The robot is grasping the green object"}}}}}}});
  });
  PlannerOptions o = Options(srv.url());
  o.api = "chat";
  HttpPlanner p(o);
  EXPECT_EQ(p.Plan("Grasp the green object").subgoals, (std::vector<Caption>{GraspingCaption(Color::kGreen)}));
  EXPECT_EQ(srv.last_request()["messages"][0]["role"], "user");
  EXPECT_TRUE(srv.last_auth().empty());  // no key in the environment: no header
}

TEST(HttpPlannerTest, TimeoutIsRetriedABoundedNumberOfTimes) {
  LoopbackServer* self = nullptr;
  LoopbackServer srv([&self](const httplib::Request&, httplib::Response& res) {
    self->Sleep(2000);
    Reply(res, {{"choices", {{{"text", kGoodText}}}}});
  });
  self = &srv;
  PlannerOptions o = Options(srv.url());
  o.timeout_s = 0.2;
  o.retries = 1;
  HttpPlanner p(o);
  try {
    p.Plan("Stack the red object on the blue object");
    FAIL() << "expected a timeout";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("in time"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("after 2 attempts"), std::string::npos) << e.what();
  }
  EXPECT_EQ(srv.requests(), 2);
}

TEST(HttpPlannerTest, ServerErrorsAreRetriedThenSucceed) {
  std::atomic<int> n{0};
  LoopbackServer srv([&n](const httplib::Request&, httplib::Response& res) {
    if (n++ == 0) {
      res.status = 503;
      res.set_content("busy", "text/plain");
      return;
    }
    Reply(res, {{"choices", {{{"text", kGoodText}}}}});
  });
  PlannerOptions o = Options(srv.url());
  o.retries = 2;
  EXPECT_EQ(HttpPlanner(o).Plan("Stack the red object on the blue object").subgoals.size(), 2u);
  EXPECT_EQ(srv.requests(), 2);
}

TEST(HttpPlannerTest, GarbageResponsesAreClearErrors) {
  std::atomic<int> kind{0};
  LoopbackServer srv([&kind](const httplib::Request&, httplib::Response& res) {
    switch (kind.load()) {
      case 0: res.set_content("<html>oops</html>", "text/html"); break;
      case 1: Reply(res, {{"result", "no choices here"}}); break;
      case 2: Reply(res, {{"choices", {{{"text", 42}}}}}); break;
      default: Reply(res, {{"choices", {{{"text", "I like turtles."}}}}}); break;
    }
  });
  HttpPlanner p(Options(srv.url()));
  const std::vector<std::string> want = {"not JSON", "choices[0].text", "choices[0].text", "maps onto no sub-goal"};
  for (int k = 0; k < 4; ++k) {
    kind = k;
    try {
      p.Plan("Stack the red object on the blue object");
      FAIL() << "case " << k;
    } catch (const Error& e) {
      EXPECT_NE(std::string(e.what()).find(want[k]), std::string::npos) << e.what();
    }
  }
  EXPECT_EQ(srv.requests(), 4);  // garbage is not retried
}

TEST(HttpPlannerTest, ClientErrorsAreNotRetriedAndNeverShowTheKey) {
  LoopbackServer srv([](const httplib::Request& req, httplib::Response& res) {
    res.status = 401;
    res.set_content("bad key: " + req.get_header_value("Authorization"), "text/plain");  // a server that echoes it
  });
  ::setenv("LCAGENT_TEST_API_KEY", "s3cret-key", 1);
  PlannerOptions o = Options(srv.url());
  o.retries = 3;
  HttpPlanner p(o);
  try {
    p.Plan("Grasp the red object");
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("401"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("LCAGENT_TEST_API_KEY"), std::string::npos) << e.what();
    EXPECT_EQ(std::string(e.what()).find("s3cret-key"), std::string::npos) << e.what();
  }
  ::unsetenv("LCAGENT_TEST_API_KEY");
  EXPECT_EQ(srv.requests(), 1);
}

// A key that straddles the 200-character cut of the quoted body must not show its first part.
TEST(HttpPlannerTest, AKeyAcrossTheSnippetCutIsRedactedWhole) {
  const std::string key = "sk-0123456789abcdefghij";
  for (size_t pad : {180u, 190u, 195u, 199u}) {
    const std::string body = std::string(pad, 'x') + key + " tail";  // not JSON: the error quotes it
    try {
      ParseCompletionBody(body, /*chat=*/false, key);
      FAIL() << pad;
    } catch (const Error& e) {
      const std::string what = e.what();
      EXPECT_NE(what.find("not JSON"), std::string::npos) << what;
      EXPECT_EQ(what.find(key.substr(0, 4)), std::string::npos) << pad << ": " << what;
      EXPECT_NE(what.find('*'), std::string::npos) << pad << ": " << what;  // the mark, maybe cut
    }
  }
}

TEST(HttpPlannerTest, NoServerIsAConnectionError) {
  std::string url;
  {
    LoopbackServer srv([](const httplib::Request&, httplib::Response&) {});
    url = srv.url();
  }  // stopped: nothing listens on that port now
  PlannerOptions o = Options(url);
  o.retries = 1;
  try {
    HttpPlanner(o).Plan("Grasp the red object");
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("cannot connect"), std::string::npos) << e.what();
  }
}

TEST(HttpPlannerTest, AServerThatTricklesItsAnswerIsCutAtTheTimeout) {
  // A valid answer sent a few bytes every 50 ms: every read succeeds within the read timeout, so
  // only a bound on the whole response stops it (it would take ~4 s; the timeout is 0.5 s).
  LoopbackServer* self = nullptr;
  LoopbackServer srv([&self](const httplib::Request&, httplib::Response& res) {
    const std::string answer = nlohmann::json{{"choices", {{{"text", kGoodText}}}}}.dump();
    res.set_chunked_content_provider("application/json", [answer, &self](size_t at, httplib::DataSink& sink) {
      if (at >= answer.size()) {
        sink.done();
        return true;
      }
      self->Sleep(50);
      const std::string piece = answer.substr(at, 4);
      return sink.write(piece.data(), piece.size());
    });
  });
  self = &srv;
  PlannerOptions o = Options(srv.url());
  o.timeout_s = 0.5;
  try {
    HttpPlanner(o).Plan("Stack the red object on the blue object");
    FAIL() << "expected the trickle to be cut";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("in time (0.5 s for the whole response)"), std::string::npos) << e.what();
  }
}

TEST(HttpPlannerTest, AResponseLargerThanTheBoundIsRefusedAndNotRetried) {
  LoopbackServer srv([](const httplib::Request&, httplib::Response& res) {
    // Valid JSON, padded past the bound: refused for its size, not its content.
    const std::string padded = std::string(kMaxResponseBytes, ' ') + nlohmann::json{{"choices", {{{"text", kGoodText}}}}}.dump();
    res.set_content(padded, "application/json");
  });
  PlannerOptions o = Options(srv.url());
  o.retries = 2;
  try {
    HttpPlanner(o).Plan("Stack the red object on the blue object");
    FAIL() << "expected the size bound";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("larger than 1 MiB"), std::string::npos) << e.what();
  }
  EXPECT_EQ(srv.requests(), 1);
}

TEST(HttpPlannerTest, TlsVerifiesTheServerCertificateByDefault) {
  LoopbackServer srv([](const httplib::Request&, httplib::Response& res) {
    Reply(res, {{"choices", {{{"text", kGoodText}}}}});
  }, /*tls=*/true);
  PlannerOptions o = Options(srv.url());
  // OpenSSL reads SSL_CERT_FILE for its default CA paths: pointed at an empty file, no CA is
  // trusted (the machine's own CAs never signed the fixture's certificate either).
  ::setenv("SSL_CERT_FILE", (kTlsDir + "README.md").c_str(), 1);
  try {
    HttpPlanner(o).Plan("Stack the red object on the blue object");
    FAIL() << "a self-signed certificate was accepted";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("did not verify"), std::string::npos) << e.what();
  }
  EXPECT_EQ(srv.requests(), 0);  // nothing was sent to the unverified server
  // Trusting the certificate (a private CA, the way a self-hosted server is reached) is the only
  // way in: there is no option that turns verification off.
  ::setenv("SSL_CERT_FILE", (kTlsDir + "loopback.crt").c_str(), 1);
  EXPECT_EQ(HttpPlanner(o).Plan("Stack the red object on the blue object").subgoals.size(), 2u);
  ::unsetenv("SSL_CERT_FILE");
  EXPECT_EQ(srv.requests(), 1);
}

TEST(HttpPlannerTest, EndpointsAndBadOptions) {
  EXPECT_EQ(ResolveEndpoint("http://127.0.0.1:8080/v1", "completions").path, "/v1/completions");
  EXPECT_EQ(ResolveEndpoint("http://127.0.0.1:8080/v1/", "chat").path, "/v1/chat/completions");
  EXPECT_EQ(ResolveEndpoint("http://localhost:11434/v1/chat/completions", "completions").path, "/v1/chat/completions");
  EXPECT_EQ(ResolveEndpoint("https://example.org", "completions").scheme_host_port, "https://example.org");
  EXPECT_THROW(ResolveEndpoint("ftp://127.0.0.1/v1", "completions"), Error);
  EXPECT_THROW(ResolveEndpoint("127.0.0.1:8080", "completions"), Error);
  EXPECT_THROW(ResolveEndpoint("http://127.0.0.1/v1", "embeddings"), Error);
  PlannerOptions o = Options("http://127.0.0.1:1/v1");
  o.timeout_s = 0;
  EXPECT_THROW(HttpPlanner{o}, Error);
  o = Options("http://127.0.0.1:1/v1");
  EXPECT_THROW(HttpPlanner(o).Plan(""), Error);  // empty instruction: refused before any request
}

}  // namespace
}  // namespace lcagent
