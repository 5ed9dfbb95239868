// Collect on MPI ranks: `mpirun -n N lcagent train ...` runs rank 0 as the learner and ranks
// 1..N-1 as actors (OpenMPI; this header does not include <mpi.h>).
//
//   rank 0 (CollectInferRun)                         rank r >= 1 (ServeActorRank)
//   MpiCollector(config)   ── config JSON ──────────►  StackEnv prototype, ActionGrid, VLM if needed
//   Collect(actor, req)    ── sub-request + weights ►  PolicyActor from the weights (kept while they
//                                                      do not change), ThreadCollector(config.actors)
//                          ◄─ stats + episode bytes ─  episodes first+lo .. first+hi-1 (or an error)
//   ~MpiCollector          ── shutdown ─────────────►  return
//
// Rank r (of A = N-1 actor ranks) runs the contiguous slice [E*(r-1)/A, E*r/A) of a request's E
// episodes; since an episode depends only on the policy snapshot and its index, the merged result
// equals a ThreadCollector's, whatever N. Every message is point-to-point; a waiting rank polls
// (MPI_Iprobe, then a short sleep) instead of spinning in a blocking call, so idle ranks leave the
// cores to the busy ones. An error on an actor rank comes back as a message and rank 0 rethrows it
// as lcagent::Error naming the rank; an exception leaving MpiSession's scope in a multi-rank job
// aborts the job (MPI_Abort) after main has printed it, so no rank is left waiting.
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "agent/agent_config.h"
#include "agent/collect_infer.h"
#include "agent/collector.h"

namespace lcagent::agent {

// MPI for one command: initialised only when the process was started by mpirun (OpenMPI's
// OMPI_COMM_WORLD_SIZE, or PMI_SIZE / PMIX_RANK, is set), finalised by the destructor; otherwise a
// no-op with rank 0 of 1, so a plain run does not touch MPI at all.
class MpiSession {
 public:
  MpiSession();
  ~MpiSession();
  MpiSession(const MpiSession&) = delete;
  MpiSession& operator=(const MpiSession&) = delete;

  // True when the environment says mpirun started this process.
  static bool LaunchedByMpirun();
  bool active() const { return active_; }
  // On rank 0 of a multi-rank job: when an actor rank dies, mpirun ends the job, and rank 0 then
  // prints one line "lcagent <command>: error: MPI actor rank R (pid P on HOST) died, and mpirun is
  // ending the job. <hint>" (the hint says how to continue) and exits 1. A no-op elsewhere.
  void SetDeathMessage(const std::string& command, const std::string& hint);
  int rank() const { return rank_; }
  int size() const { return size_; }

 private:
  bool active_ = false;
  int rank_ = 0, size_ = 1;
  int uncaught_ = 0;
};

// Rank 0's collector: ranks 1..size-1 of MPI_COMM_WORLD run the episodes (MPI must be initialised
// and the world must have at least 2 ranks). The constructor sends `config` to every actor rank.
class MpiCollector : public EpisodeCollector {
 public:
  explicit MpiCollector(const AgentConfig& config);
  ~MpiCollector() override;  // Shutdown()

  std::vector<Episode> Collect(const policy::PolicyActor& actor, const CollectRequest& request) override;
  // Sums of the actor ranks' stats; wall_s is rank 0's wall clock of the whole Collect.
  const CollectStats& last_stats() const override { return stats_; }
  // Tells the actor ranks to return from ServeActorRank (idempotent).
  void Shutdown();
  int actor_ranks() const { return size_ - 1; }

 private:
  int size_ = 1;
  bool shut_down_ = false;
  std::vector<uint8_t> last_weights_;  // what the actor ranks hold
  CollectStats stats_;
};

// A CollectorFactory that builds an MpiCollector (for CollectInferRun::Create / Resume).
CollectorFactory MpiCollectorFactory();

// An actor rank's loop (rank >= 1): serves rank 0's requests until the shutdown message.
void ServeActorRank();

// The policy's wire format (the request and stats messages: agent/mpi_messages.h).
// A snapshot's weights and architecture as an in-memory safetensors image.
std::vector<uint8_t> SerializePolicyWeights(const policy::PolicyActor& actor);
// A frozen actor from SerializePolicyWeights' bytes (bit-identical weights).
std::unique_ptr<policy::PolicyActor> PolicyActorFromWeights(const uint8_t* bytes, size_t size);
}  // namespace lcagent::agent
