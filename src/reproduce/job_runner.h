// Carries out the jobs of a reproduction: each as a child process of the lcagent binary, a few at a
// time, the costliest ready one first, each after the jobs it reads. What survives an interruption:
//   REPORT/<id>.json      the job's --json output, renamed into place when it ended: the job is done
//   REPORT/<id>.job.json  the flags, revision, time and how it ended (ran, adopted)
//   REPORT/<id>/          what the command wrote (a run directory, a video)
//   REPORT/<id>.log       its stderr, every attempt
//   REPORT/jobs.csv       one line per job that ended, in the order they ended
// A second call skips what is done and says so; a kill -9 of the runner kills its children
// (PR_SET_PDEATHSIG) and loses at most the jobs in flight, which continue from their checkpoints.
#pragma once

#include <string>
#include <vector>

#include "reproduce/job.h"

namespace lcagent::reproduce {

// Where finished runs made elsewhere may be taken from: a job whose id starts with `prefix` looks
// for DIR/<the rest of its id> (a run directory and its .json beside it, as the result scripts
// and earlier reports leave them).
struct AdoptSource {
  std::string prefix;  // "" matches every job
  std::string dir;
};
// "explore/grid=runs/regime" or "runs/old_report" (prefix ""); throws lcagent::Error on an empty part.
AdoptSource ParseAdoptSource(const std::string& text);

struct RunnerOptions {
  std::string report;    // the report directory (absolute)
  std::string binary;    // the lcagent binary the jobs run
  std::string assets;    // LCAGENT_ASSETS for the jobs ("" leaves it unset)
  std::string revision;  // the revision of `binary` (adoption checks it)
  int parallel = 2;      // jobs at a time
  int attempts = 3;      // starts of a job that fails (each resumes where the last stopped)
  bool progress = true;  // a progress line with the ETA on stderr
  std::vector<AdoptSource> adopt;
  bool adopt_any_revision = false;  // adopt runs whatever revision made them (recorded as such)
};

enum class JobState { kDoneBefore, kAdopted, kRan, kFailed, kBlocked };
const char* JobStateName(JobState s);

struct JobOutcome {
  std::string id;
  JobState state;
  double wall_s = 0;  // its seconds, with those of the earlier calls it resumed from (0 for done before, adopted, blocked)
  std::string note;   // why it failed or was blocked; where it was adopted from
};

// Checks before anything runs: ids unique, every `after` names an earlier job, and a job done
// before with other flags (REPORT/<id>.job.json) is refused with the fix (another --out, or remove
// REPORT/<id>*). Throws lcagent::Error.
void CheckPlan(const std::vector<Job>& jobs, const std::string& report);

// The one-writer lock of a report directory (flock on REPORT/.reproduce.lock), held for as long as
// the object lives. Creates REPORT. Throws lcagent::Error when another reproduction holds it.
class ReportLock {
 public:
  explicit ReportLock(const std::string& report);
  ~ReportLock();
  ReportLock(const ReportLock&) = delete;
  ReportLock& operator=(const ReportLock&) = delete;

 private:
  int fd_ = -1;
};

// Runs every job not yet done; returns one outcome per job, in the order of `jobs`. Throws
// lcagent::Error only for what stops everything (a report directory it cannot write, a plan
// CheckPlan refuses); a job that fails after its attempts is an outcome. `lock` is REPORT's, held
// by the caller (who may write the report's own files under it first).
std::vector<JobOutcome> RunJobs(const std::vector<Job>& jobs, const RunnerOptions& options, const ReportLock& lock);
// The same, taking REPORT's lock for the run (and refusing when another reproduction holds it).
std::vector<JobOutcome> RunJobs(const std::vector<Job>& jobs, const RunnerOptions& options);

// The job's flags with "{dir}", "{report}" and "{assets}" replaced.
std::vector<std::string> ExpandArgs(const std::vector<std::string>& args, const std::string& report,
                                    const std::string& id, const std::string& assets);

// Seconds left of a reproduction: the cost still to do at the pace measured so far, where the
// pace starts at the stage table's (PRIOR_COST_S of cost at `parallel` jobs at a time) and the
// measured one takes over as work is done. A pace from the first seconds alone said 50 h for a
// 12 h plan: a resumed training logs its first steps before its first gradient step.
double RemainingSeconds(double done_cost, double total_cost, double elapsed_s, int parallel,
                        double prior_cost_s = 1800);

// The revision recorded beside a directory of runs: DIR/bin/COMMIT (the result scripts' pinned
// binary: a commit, then "dirty: ..." lines) or DIR/bin/REVISION (a report's), in DIR or the
// nearest folder above it that has one; "" when none does.
std::string RecordedRevision(const std::string& dir);

}  // namespace lcagent::reproduce
