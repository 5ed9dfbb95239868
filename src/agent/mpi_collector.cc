#include "agent/mpi_collector.h"

#include "agent/mpi_messages.h"

#include <mpi.h>  // C API only: CMakeLists.txt sets OMPI_SKIP_MPICXX (no libmpi_cxx)
#include <signal.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cstdio>
#include <climits>
#include <cstdlib>
#include <cstring>
#include <exception>
#include <thread>

#include <nlohmann/json.hpp>
#include <torch/torch.h>

#include "core/byte_stream.h"
#include "core/error.h"
#include "core/files.h"
#include "io/safetensors.h"
#include "nn/state_dict_loader.h"
#include "nn/tensor_file.h"
#include "policy/policy_actor.h"
#include "policy/policy_net.h"
#include "vlm/detector.h"

namespace lcagent::agent {
namespace {

using Clock = std::chrono::steady_clock;

constexpr int kCommandTag = 5101;  // rank 0 -> actor ranks
constexpr int kReplyTag = 5102;    // actor ranks -> rank 0
constexpr uint8_t kConfigMsg = 1, kCollectMsg = 2, kShutdownMsg = 3;
constexpr uint8_t kReplyOk = 0, kReplyError = 1;

int WorldRank() {
  int r = 0;
  MPI_Comm_rank(MPI_COMM_WORLD, &r);
  return r;
}

int WorldSize() {
  int s = 1;
  MPI_Comm_size(MPI_COMM_WORLD, &s);
  return s;
}

// Waits for the requests without spinning a core: test, and sleep briefly while pending.
void WaitAll(std::vector<MPI_Request>& requests) {
  int spins = 0;
  for (;;) {
    int done = 0;
    MPI_Testall(static_cast<int>(requests.size()), requests.data(), &done, MPI_STATUSES_IGNORE);
    if (done) return;
    if (++spins < 200) {
      std::this_thread::yield();
    } else {
      std::this_thread::sleep_for(std::chrono::microseconds(500));
    }
  }
}

int CheckedCount(size_t n, const char* what) {
  if (n > static_cast<size_t>(INT_MAX)) {
    throw Error(std::string("an MPI ") + what + " message of " + std::to_string(n) + " bytes exceeds 2 GiB");
  }
  return static_cast<int>(n);
}

// Sends one message to each destination (messages[i] to dests[i]) and waits for all.
void SendAll(const std::vector<int>& dests, const std::vector<std::vector<uint8_t>>& messages, int tag) {
  std::vector<MPI_Request> requests(dests.size());
  for (size_t i = 0; i < dests.size(); ++i) {
    MPI_Isend(messages[i].data(), CheckedCount(messages[i].size(), "send"), MPI_BYTE, dests[i], tag,
              MPI_COMM_WORLD, &requests[i]);
  }
  WaitAll(requests);
}

// Receives the next message with `tag` from `source` (or MPI_ANY_SOURCE), polling between probes.
std::vector<uint8_t> Receive(int source, int tag, int* from) {
  MPI_Status status;
  int flag = 0, spins = 0;
  for (;;) {
    MPI_Iprobe(source, tag, MPI_COMM_WORLD, &flag, &status);
    if (flag) break;
    if (++spins < 200) {
      std::this_thread::yield();
    } else {
      std::this_thread::sleep_for(std::chrono::microseconds(500));
    }
  }
  int count = 0;
  MPI_Get_count(&status, MPI_BYTE, &count);
  std::vector<uint8_t> bytes(static_cast<size_t>(count));
  MPI_Recv(bytes.data(), count, MPI_BYTE, status.MPI_SOURCE, tag, MPI_COMM_WORLD, MPI_STATUS_IGNORE);
  if (from) *from = status.MPI_SOURCE;
  return bytes;
}

// The slice of a request's episodes that actor rank `r` (1-based, of `actors`) runs.
std::pair<int, int> Slice(int episodes, int r, int actors) {
  const int64_t lo = int64_t(episodes) * (r - 1) / actors, hi = int64_t(episodes) * r / actors;
  return {static_cast<int>(lo), static_cast<int>(hi)};
}

std::vector<uint8_t> Reply(uint8_t status, const CollectStats& stats, const std::vector<uint8_t>& payload) {
  ByteWriter w;
  w.Put(status);
  w.PutBytes(SerializeCollectStats(stats));
  w.PutBytes(payload);
  return std::move(w.out);
}

// What an actor rank holds between requests.
struct ActorRankState {
  AgentConfig config;
  std::unique_ptr<StackEnv> prototype;  // owns the scene the collector's envs copy
  std::shared_ptr<const vlm::Detector> detector;
  std::unique_ptr<ThreadCollector> collector;
  std::unique_ptr<policy::PolicyActor> actor;
  std::string setup_error;  // why the config could not be set up (reported with the next request)

  void Setup(const std::string& json_text) {
    collector.reset();
    actor.reset();
    detector.reset();
    prototype.reset();
    setup_error.clear();
    try {
      nlohmann::json j;
      try {
        j = nlohmann::json::parse(json_text);
      } catch (const nlohmann::json::exception& e) {
        throw Error(std::string("the run config from rank 0 is not valid JSON (") + e.what() + ")");
      }
      config = AgentConfigFromJson(j, "the run config from rank 0");
      prototype = std::make_unique<StackEnv>(config.env, ParseTask(config.task));
      if (NeedsImages(config.rewards)) {
        const std::string dir = ResolvedVlmDir(config);
        try {
          detector = std::make_shared<const vlm::Detector>(vlm::Detector::Load(dir));
        } catch (const Error& e) {
          throw Error("cannot load the VLM from " + dir + ": " + e.what() +
                      " (every machine of the job needs the VLM directory at the same path)");
        }
      }
      const policy::ActionGrid grid{config.policy.grid, config.env.workspace_half};
      collector = std::make_unique<ThreadCollector>(prototype->model(), config.env, grid, config.actors, detector);
    } catch (const std::exception& e) {
      collector.reset();
      setup_error = e.what();
    }
  }

  // Runs one collect message (sub-request + optional weights) and returns the reply.
  std::vector<uint8_t> Collect(ByteReader& r) {
    try {
      const auto [req_bytes, req_size] = r.GetBytes();
      const auto [w_bytes, w_size] = r.GetBytes();
      r.ExpectEnd();
      if (!setup_error.empty()) throw Error(setup_error);
      if (!collector) throw Error("a collect request came before the run config");
      const CollectRequest request = DeserializeCollectRequest(req_bytes, req_size);
      if (w_size > 0) {
        actor.reset();
        actor = PolicyActorFromWeights(w_bytes, w_size);
      }
      if (!actor) throw Error("a collect request without weights came before any weights");
      const std::vector<Episode> episodes = collector->Collect(*actor, request);
      return Reply(kReplyOk, collector->last_stats(), SerializeEpisodes(episodes));
    } catch (const std::exception& e) {
      const std::string what = e.what();
      return Reply(kReplyError, CollectStats{}, std::vector<uint8_t>(what.begin(), what.end()));
    }
  }
};

// ---- a rank that dies ----
//
// When a rank dies (kill -9, a crash), OpenMPI's mpirun ends the job: it sends SIGTERM to every
// other rank and SIGKILL a moment later. Rank 0 then says which actor rank died and how to go on.
// It learns the actors' pids and hosts when the session starts; on SIGTERM it asks the kernel
// which of those on its own host are gone. The actor ranks ignore SIGTERM so that the living ones
// are still there when rank 0 looks (mpirun's SIGKILL ends them).

constexpr int kMaxWatchedRanks = 256;

// What rank 0's SIGTERM handler reads. A signal handler can reach nothing but globals and may call
// only async-signal-safe functions, so everything is formatted before it is installed: this is the
// one piece of global state, written only while no handler is installed.
struct DeathWatch {
  int ranks = 0;                        // actor ranks watched: 1..ranks
  pid_t pid[kMaxWatchedRanks + 1] = {};
  bool local[kMaxWatchedRanks + 1] = {};  // on rank 0's host: the kernel can tell whether it lives
  char name[kMaxWatchedRanks + 1][128] = {};
  char prefix[64] = {};
  char hint[1024] = {};
};
DeathWatch g_watch;

void WriteAll(const char* text) {
  for (size_t n = std::strlen(text); n > 0;) {
    const ssize_t w = ::write(STDERR_FILENO, text, n);
    if (w <= 0) return;
    text += w;
    n -= static_cast<size_t>(w);
  }
}

void OnJobEnded(int) {
  WriteAll(g_watch.prefix);
  int dead = 0;
  for (int r = 1; r <= g_watch.ranks; ++r) {
    if (g_watch.local[r] && ::kill(g_watch.pid[r], 0) != 0 && errno == ESRCH) {
      WriteAll(dead++ ? ", " : "");
      WriteAll(g_watch.name[r]);
    }
  }
  WriteAll(dead ? " died" : "an MPI rank ended (mpirun names it below)");
  WriteAll(", and mpirun is ending the job. ");
  WriteAll(g_watch.hint);
  WriteAll("\n");
  ::_exit(1);
}

// Who a rank is, for the watch: sent once to rank 0.
struct RankIdentity {
  int32_t pid = 0;
  char host[64] = {};
};

RankIdentity ThisRank() {
  RankIdentity me;
  me.pid = static_cast<int32_t>(::getpid());
  ::gethostname(me.host, sizeof(me.host) - 1);
  return me;
}

// Rank 0: fills the watch from every rank's identity and installs the handler.
void WatchActorRanks(const std::vector<RankIdentity>& all) {
  g_watch.ranks = std::min(static_cast<int>(all.size()) - 1, kMaxWatchedRanks);
  for (int r = 1; r <= g_watch.ranks; ++r) {
    g_watch.pid[r] = all[r].pid;
    g_watch.local[r] = std::strncmp(all[r].host, all[0].host, sizeof(all[r].host)) == 0;
    std::snprintf(g_watch.name[r], sizeof(g_watch.name[r]), "MPI actor rank %d (pid %d on %s)", r,
                  static_cast<int>(all[r].pid), all[r].host);
  }
  std::snprintf(g_watch.prefix, sizeof(g_watch.prefix), "lcagent: error: ");
  std::snprintf(g_watch.hint, sizeof(g_watch.hint), "Nothing the run finished is lost.");
  ::signal(SIGTERM, OnJobEnded);
}

}  // namespace

// ---- MpiSession ----

void MpiSession::SetDeathMessage(const std::string& command, const std::string& hint) {
  if (!active_ || rank_ != 0 || size_ < 2) return;
  ::signal(SIGTERM, SIG_DFL);  // not while the handler could read it
  std::snprintf(g_watch.prefix, sizeof(g_watch.prefix), "lcagent %s: error: ", command.c_str());
  std::snprintf(g_watch.hint, sizeof(g_watch.hint), "%s", hint.c_str());
  ::signal(SIGTERM, OnJobEnded);
}

bool MpiSession::LaunchedByMpirun() {
  for (const char* var : {"OMPI_COMM_WORLD_SIZE", "PMI_SIZE", "PMIX_RANK"}) {
    if (std::getenv(var)) return true;
  }
  return false;
}

MpiSession::MpiSession() : uncaught_(std::uncaught_exceptions()) {
  if (!LaunchedByMpirun()) return;
  int initialized = 0;
  MPI_Initialized(&initialized);
  if (!initialized) {
    int provided = 0;
    // Only the main thread calls MPI (actor threads never do).
    MPI_Init_thread(nullptr, nullptr, MPI_THREAD_FUNNELED, &provided);
  }
  active_ = true;
  rank_ = WorldRank();
  size_ = WorldSize();
  if (size_ < 2) return;
  const RankIdentity me = ThisRank();
  std::vector<RankIdentity> all(rank_ == 0 ? static_cast<size_t>(size_) : 0);
  MPI_Gather(&me, sizeof(me), MPI_BYTE, all.data(), sizeof(me), MPI_BYTE, 0, MPI_COMM_WORLD);
  if (rank_ == 0) {
    WatchActorRanks(all);
  } else {
    ::signal(SIGTERM, SIG_IGN);  // see DeathWatch: alive until mpirun's SIGKILL
  }
}

MpiSession::~MpiSession() {
  if (!active_) return;
  if (rank_ == 0 && size_ > 1) ::signal(SIGTERM, SIG_DFL);  // what follows is no rank's death
  if (std::uncaught_exceptions() > uncaught_ && size_ > 1) {
    // The command failed: main prints the error on the way out, then this aborts every rank (the
    // others may be waiting for a message that will never come).
    std::atexit([] { MPI_Abort(MPI_COMM_WORLD, 1); });
    return;
  }
  MPI_Finalize();
}

// ---- wire formats (the request and stats messages: agent/mpi_messages.h) ----

std::vector<uint8_t> SerializePolicyWeights(const policy::PolicyActor& actor) {
  const auto named = NamedStateTensors(actor.net());
  std::vector<torch::Tensor> keep;  // contiguous CPU copies, alive until serialised
  std::vector<TensorToWrite> tensors;
  for (const auto& [name, t] : named) {
    keep.push_back(t.detach().to(torch::kCPU).contiguous());
    const torch::Tensor& c = keep.back();
    TensorToWrite w;
    w.name = name;
    w.dtype = FromTorchDtype(c.scalar_type(), "policy weight " + name);
    w.shape = c.sizes().vec();
    w.data = c.data_ptr();
    w.nbytes = c.numel() * c.element_size();
    tensors.push_back(std::move(w));
  }
  return SerializeSafetensors(tensors, {{"config", policy::PolicyConfigToJson(actor.config()).dump()}});
}

std::unique_ptr<policy::PolicyActor> PolicyActorFromWeights(const uint8_t* bytes, size_t size) {
  const std::string source = "policy weights from rank 0";
  const SafetensorsFile file = ParseSafetensors(bytes, size, source);
  auto it = file.metadata.find("config");
  if (it == file.metadata.end()) throw Error(source + ": no \"config\" metadata");
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(it->second);
  } catch (const nlohmann::json::exception& e) {
    throw Error(source + ": the config metadata is not valid JSON (" + e.what() + ")");
  }
  policy::PolicyNet net(policy::PolicyConfigFromJson(j, source), 0);
  LoadStateDict(*net, TensorsFromSafetensors(file), source);
  net->eval();
  return std::make_unique<policy::PolicyActor>(net);
}

// ---- rank 0 ----

MpiCollector::MpiCollector(const AgentConfig& config) {
  int initialized = 0;
  MPI_Initialized(&initialized);
  if (!initialized) throw Error("MpiCollector needs MPI: start the command with mpirun");
  size_ = WorldSize();
  if (WorldRank() != 0) throw Error("MpiCollector runs on rank 0 only");
  if (size_ < 2) throw Error("MpiCollector needs at least 2 MPI ranks (rank 0 learns, the others collect)");
  ByteWriter w;
  w.Put(kConfigMsg);
  const std::string text = AgentConfigToJson(config).dump();
  w.out.insert(w.out.end(), text.begin(), text.end());
  std::vector<int> dests;
  for (int r = 1; r < size_; ++r) dests.push_back(r);
  SendAll(dests, std::vector<std::vector<uint8_t>>(dests.size(), w.out), kCommandTag);
}

MpiCollector::~MpiCollector() {
  try {
    Shutdown();
  } catch (...) {
    // a destructor must not throw; the job ends anyway
  }
}

void MpiCollector::Shutdown() {
  if (shut_down_) return;
  shut_down_ = true;
  std::vector<int> dests;
  for (int r = 1; r < size_; ++r) dests.push_back(r);
  SendAll(dests, std::vector<std::vector<uint8_t>>(dests.size(), std::vector<uint8_t>{kShutdownMsg}), kCommandTag);
}

std::vector<Episode> MpiCollector::Collect(const policy::PolicyActor& actor, const CollectRequest& request) {
  if (shut_down_) throw Error("MpiCollector::Collect after Shutdown");
  if (request.episodes < 0) throw Error("a negative number of episodes was requested");
  const auto start = Clock::now();
  const int actors = size_ - 1;
  std::vector<uint8_t> weights = SerializePolicyWeights(actor);
  const bool same = weights == last_weights_;
  std::vector<int> dests;
  std::vector<std::vector<uint8_t>> messages;
  for (int r = 1; r <= actors; ++r) {
    const auto [lo, hi] = Slice(request.episodes, r, actors);
    CollectRequest part = request;
    part.first_episode = request.first_episode + lo;
    part.episodes = hi - lo;
    ByteWriter w;
    w.Put(kCollectMsg);
    w.PutBytes(SerializeCollectRequest(part));
    if (same) {
      w.PutBytes(nullptr, 0);  // the actor ranks keep the snapshot they have
    } else {
      w.PutBytes(weights);
    }
    dests.push_back(r);
    messages.push_back(std::move(w.out));
  }
  last_weights_.clear();  // unknown until every rank has replied without error
  SendAll(dests, messages, kCommandTag);
  messages.clear();

  std::vector<std::vector<Episode>> parts(actors);
  std::vector<std::string> errors(actors);  // per rank, reported in rank order
  CollectStats sum;
  for (int n = 0; n < actors; ++n) {
    int from = 0;
    const std::vector<uint8_t> reply = Receive(MPI_ANY_SOURCE, kReplyTag, &from);
    const std::string rank = "MPI actor rank " + std::to_string(from);
    ByteReader r(reply.data(), reply.size(), "the reply of " + rank);
    const uint8_t status = r.Get<uint8_t>();
    const auto [stats_bytes, stats_size] = r.GetBytes();
    const auto [payload, payload_size] = r.GetBytes();
    r.ExpectEnd();
    if (status == kReplyError) {
      errors[from - 1] = rank + ": " + std::string(reinterpret_cast<const char*>(payload), payload_size);
      continue;
    }
    if (status != kReplyOk) r.Fail("reply status " + std::to_string(status));
    sum += DeserializeCollectStats(stats_bytes, stats_size);
    parts[from - 1] = DeserializeEpisodes(payload, payload_size);
    const auto [lo, hi] = Slice(request.episodes, from, actors);
    if (static_cast<int>(parts[from - 1].size()) != hi - lo) {
      throw Error(rank + " returned " + std::to_string(parts[from - 1].size()) + " episodes, expected " +
                  std::to_string(hi - lo));
    }
  }
  std::string failed;
  for (const std::string& e : errors) {
    if (!e.empty()) failed += (failed.empty() ? "" : "; ") + e;
  }
  if (!failed.empty()) throw Error(failed);
  std::vector<Episode> episodes;
  episodes.reserve(request.episodes);
  for (auto& p : parts) {
    for (Episode& e : p) {
      const int64_t expected = request.first_episode + static_cast<int64_t>(episodes.size());
      if (e.index != expected) {
        throw Error("MPI actor ranks returned episode " + std::to_string(e.index) + " where " +
                    std::to_string(expected) + " belongs");
      }
      episodes.push_back(std::move(e));
    }
  }
  last_weights_ = std::move(weights);
  stats_ = sum;
  stats_.wall_s = SecondsSince(start);
  return episodes;
}

CollectorFactory MpiCollectorFactory() {
  return [](const mjModel*, const AgentConfig& config, std::shared_ptr<const vlm::Detector>) {
    return std::unique_ptr<EpisodeCollector>(std::make_unique<MpiCollector>(config));
  };
}

// ---- actor ranks ----

void ServeActorRank() {
  int initialized = 0;
  MPI_Initialized(&initialized);
  if (!initialized) throw Error("ServeActorRank needs MPI: start the command with mpirun");
  ActorRankState state;
  for (;;) {
    const std::vector<uint8_t> msg = Receive(0, kCommandTag, nullptr);
    if (msg.empty()) throw Error("an empty message from rank 0");
    switch (msg[0]) {
      case kShutdownMsg:
        return;
      case kConfigMsg:
        state.Setup(std::string(reinterpret_cast<const char*>(msg.data()) + 1, msg.size() - 1));
        break;
      case kCollectMsg: {
        ByteReader r(msg.data() + 1, msg.size() - 1, "a collect message from rank 0");
        const std::vector<uint8_t> reply = state.Collect(r);
        SendAll({0}, {reply}, kReplyTag);
        break;
      }
      default:
        throw Error("an unknown message kind " + std::to_string(msg[0]) + " from rank 0");
    }
  }
}

}  // namespace lcagent::agent
