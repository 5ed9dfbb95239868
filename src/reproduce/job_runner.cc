#include "reproduce/job_runner.h"

#include <fcntl.h>
#include <signal.h>
#include <sys/file.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cstring>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <sstream>
#include <thread>

#include <fmt/format.h>

#include "core/error.h"
#include "core/files.h"
#include "core/progress.h"
#include "core/run_directory.h"
#include "core/text.h"
#include "reproduce/child_process.h"

namespace lcagent::reproduce {

namespace fs = std::filesystem;

namespace {

std::string Path(const std::string& report, const std::string& id, const std::string& suffix = "") {
  return (fs::path(report) / (id + suffix)).string();
}

std::string NowText() {
  const std::time_t t = std::time(nullptr);
  char buf[32];
  std::strftime(buf, sizeof(buf), "%Y-%m-%dT%H:%M:%SZ", std::gmtime(&t));
  return buf;
}

// The value at a dotted path ("policy.head") of a JSON object, or null.
nlohmann::json At(const nlohmann::json& j, const std::string& dotted) {
  const nlohmann::json* cur = &j;
  size_t start = 0;
  while (start <= dotted.size()) {
    const size_t dot = std::min(dotted.find('.', start), dotted.size());
    const std::string key = dotted.substr(start, dot - start);
    if (!cur->is_object() || !cur->contains(key)) return nullptr;
    cur = &(*cur)[key];
    start = dot + 1;
  }
  return *cur;
}

bool SameValue(const nlohmann::json& a, const nlohmann::json& b) {
  if (a.is_number() && b.is_number()) return std::abs(a.get<double>() - b.get<double>()) < 1e-9;
  return a == b;
}

// The last few lines of a log, for the note of a failure.
std::string Tail(const std::string& path, size_t lines) {
  std::ifstream in(path);
  std::vector<std::string> all;
  for (std::string line; std::getline(in, line);)
    if (!Trim(line).empty()) all.push_back(line);
  if (all.size() > lines) all.erase(all.begin(), all.end() - static_cast<long>(lines));
  return Join(all, "\n");
}

// env_steps of the last row of a run's metrics.csv (the column of that name), or -1 when it has no
// row yet.
int64_t LastEnvSteps(const std::string& metrics) {
  std::ifstream in(metrics);
  std::string header, line, last;
  if (!std::getline(in, header)) return -1;
  while (std::getline(in, line))
    if (!line.empty()) last = line;
  const std::vector<std::string> names = SplitCsvLine(header), cells = SplitCsvLine(last);
  const auto column = std::find(names.begin(), names.end(), "env_steps");
  const size_t c = static_cast<size_t>(column - names.begin());
  if (column == names.end() || c >= cells.size()) return -1;
  try {
    return std::stoll(cells[c]);
  } catch (...) {
    return -1;
  }
}

// The revision a bin/ folder records: REVISION (a report's), or COMMIT (the result scripts': a
// commit, then "dirty: ..." lines).
std::string RevisionIn(const fs::path& bin) {
  if (fs::exists(bin / "REVISION")) return Trim(ReadTextFile((bin / "REVISION").string()));
  if (fs::exists(bin / "COMMIT")) {
    std::istringstream in(ReadTextFile((bin / "COMMIT").string()));
    std::string commit, more;
    std::getline(in, commit);
    bool dirty = false;
    while (std::getline(in, more)) dirty |= more.rfind("dirty:", 0) == 0;
    return Trim(commit) + (dirty ? "-dirty" : "");
  }
  return "";
}

// " (ETA 2h 05m)", or "" before anything is left to estimate.
std::string EtaFor(double done_cost, double total_cost, double elapsed_s, int parallel) {
  if (!(total_cost > done_cost)) return "";
  return " (ETA " + DurationText(RemainingSeconds(done_cost, total_cost, elapsed_s, parallel)) + ")";
}

// How often a running job's time so far is written to REPORT/<id>.elapsed (a kill loses at most this).
constexpr double kElapsedEvery_s = 30;

// The seconds an earlier call's runs of a job took (REPORT/<id>.elapsed), 0 when none is recorded
// or the file does not hold a number.
double EarlierSeconds(const std::string& path) {
  if (!fs::exists(path)) return 0;
  try {
    return std::max(0.0, std::stod(ReadTextFile(path)));
  } catch (const std::exception&) {
    return 0;
  }
}

struct Slot {
  size_t job;
  pid_t pid;
  std::chrono::steady_clock::time_point start;
  int attempt;
};

}  // namespace

const char* JobStateName(JobState s) {
  switch (s) {
    case JobState::kDoneBefore: return "done before";
    case JobState::kAdopted: return "adopted";
    case JobState::kRan: return "ran";
    case JobState::kFailed: return "failed";
    case JobState::kBlocked: return "blocked";
  }
  return "?";
}

ReportLock::ReportLock(const std::string& report) {
  fs::create_directories(report);
  const std::string path = (fs::path(report) / ".reproduce.lock").string();
  fd_ = ::open(path.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
  if (fd_ < 0) throw Error(fmt::format("reproduce: cannot open {}: {}", path, std::strerror(errno)));
  if (::flock(fd_, LOCK_EX | LOCK_NB) != 0) {
    ::close(fd_);
    throw Error(fmt::format("reproduce: another reproduction is running in {} (it holds {}); wait for it or "
                            "give another --out",
                            report, path));
  }
}

ReportLock::~ReportLock() { ::close(fd_); }

AdoptSource ParseAdoptSource(const std::string& text) {
  const size_t eq = text.find('=');
  AdoptSource s;
  if (eq == std::string::npos) {
    s.dir = text;
  } else {
    s.prefix = text.substr(0, eq);
    s.dir = text.substr(eq + 1);
    if (s.prefix.empty()) throw Error("--adopt '" + text + "': the part before '=' (a job prefix such as explore/grid) is empty");
  }
  if (s.dir.empty()) throw Error("--adopt '" + text + "': no directory given (--adopt DIR or --adopt PREFIX=DIR)");
  while (!s.prefix.empty() && s.prefix.back() == '/') s.prefix.pop_back();
  return s;
}

std::vector<std::string> ExpandArgs(const std::vector<std::string>& args, const std::string& report,
                                    const std::string& id, const std::string& assets) {
  const std::string dir = Path(report, id);
  std::vector<std::string> out;
  for (std::string a : args) {
    for (const auto& [key, value] : std::vector<std::pair<std::string, std::string>>{
             {"{dir}", dir}, {"{report}", report}, {"{assets}", assets}}) {
      for (size_t at = a.find(key); at != std::string::npos; at = a.find(key, at + value.size()))
        a.replace(at, key.size(), value);
    }
    out.push_back(a);
  }
  return out;
}

double RemainingSeconds(double done_cost, double total_cost, double elapsed_s, int parallel, double prior_cost_s) {
  const double left = std::max(0.0, total_cost - std::max(0.0, done_cost));
  // Wall seconds per second of cost: the table's pace counted as PRIOR_COST_S of work already done.
  const double pace = (std::max(0.0, elapsed_s) + prior_cost_s / std::max(1, parallel)) /
                      (std::max(0.0, done_cost) + prior_cost_s);
  return left * pace;
}

std::string RecordedRevision(const std::string& dir) {
  // The result scripts pin their binary at their OUT; an --adopt PREFIX=DIR may name a folder
  // inside it (OUT/mixture), so the nearest of DIR and its parents that has one counts.
  const fs::path start = fs::absolute(dir).lexically_normal();
  for (fs::path at = start; !at.empty(); at = at.parent_path()) {
    if (std::string revision = RevisionIn(at / "bin"); !revision.empty()) return revision;
    if (at == at.parent_path()) break;
  }
  return "";
}

void CheckPlan(const std::vector<Job>& jobs, const std::string& report) {
  std::set<std::string> seen;
  for (const Job& j : jobs) {
    if (!seen.insert(j.id).second) throw Error("reproduce: two jobs have the id " + j.id + " (a stage table error)");
    for (const std::string& a : j.after) {
      if (!seen.count(a)) throw Error(fmt::format("reproduce: job {} reads {}, which is not an earlier job", j.id, a));
    }
    const std::string marker = Path(report, j.id, ".job.json");
    if (!fs::exists(marker)) continue;
    const nlohmann::json done = ReadJsonFile(marker);
    if (done.value("args", nlohmann::json()) != nlohmann::json(j.args)) {
      throw Error(fmt::format(
          "reproduce: {} was made with other flags than this plan gives it (another --quick/--full or --seeds, or "
          "another version): {} against {}; give another --out, or remove {}* to make it again",
          Path(report, j.id), done.value("args", nlohmann::json()).dump(), nlohmann::json(j.args).dump(),
          Path(report, j.id)));
    }
  }
}

std::vector<JobOutcome> RunJobs(const std::vector<Job>& jobs, const RunnerOptions& o) {
  const ReportLock lock(o.report);
  return RunJobs(jobs, o, lock);
}

std::vector<JobOutcome> RunJobs(const std::vector<Job>& jobs, const RunnerOptions& o, const ReportLock&) {
  CheckPlan(jobs, o.report);
  const std::string jobs_csv = (fs::path(o.report) / "jobs.csv").string();
  if (!fs::exists(jobs_csv)) AppendLine(jobs_csv, "ended,id,stage,state,wall_s,attempts,revision");
  // One line of jobs.csv as a job ends (ran, adopted or failed), in the order they end.
  auto log_line = [&](size_t i, const char* state, double wall_s, int attempts, const std::string& revision) {
    AppendLine(jobs_csv, fmt::format("{},{},{},{},{:.1f},{},{}", NowText(), jobs[i].id, jobs[i].stage, state, wall_s,
                                     attempts, revision));
  };

  std::vector<JobOutcome> outcomes(jobs.size());
  std::map<std::string, size_t> index;
  enum class Phase { kPending, kRunning, kEnded };
  std::vector<Phase> phase(jobs.size(), Phase::kPending);
  auto done = [&](size_t i) { return fs::exists(Path(o.report, jobs[i].id, ".json")); };
  auto record = [&](size_t i, JobState state, double wall_s, int attempts, const nlohmann::json& extra) {
    nlohmann::json marker = {{"args", jobs[i].args}, {"state", JobStateName(state)}, {"wall_s", wall_s},
                             {"attempts", attempts}, {"ended", NowText()}, {"revision", o.revision}};
    if (extra.is_object()) marker.update(extra);
    WriteFileAtomically(Path(o.report, jobs[i].id, ".job.json"), marker.dump(2) + "\n");
    log_line(i, JobStateName(state), wall_s, attempts, marker.value("revision", ""));
  };

  // What is done already, and what can be adopted.
  double to_run_cost = 0;
  for (size_t i = 0; i < jobs.size(); ++i) {
    const Job& j = jobs[i];
    index[j.id] = i;
    outcomes[i].id = j.id;
    if (done(i)) {
      outcomes[i].state = JobState::kDoneBefore;
      phase[i] = Phase::kEnded;
      continue;
    }
    for (const AdoptSource& src : o.adopt) {
      if (j.expect.empty()) break;
      if (!src.prefix.empty() && j.id != src.prefix && j.id.rfind(src.prefix + "/", 0) != 0) continue;
      const std::string rel = src.prefix.empty() ? j.id : j.id.substr(std::min(j.id.size(), src.prefix.size() + 1));
      const fs::path run = fs::path(src.dir) / rel;
      const fs::path json = fs::path(src.dir) / (rel + ".json");
      if (!fs::exists(json) || !fs::exists(run / "config.json")) continue;
      const nlohmann::json config = ReadJsonFile((run / "config.json").string());
      std::string mismatch;
      for (const auto& [key, want] : j.expect.items()) {
        if (!SameValue(At(config, key), want)) {
          mismatch = fmt::format("{} is {}, the job's {}", key, At(config, key).dump(), want.dump());
          break;
        }
      }
      std::string revision = RecordedRevision(src.dir);
      if (revision.empty()) revision = "unknown";
      if (mismatch.empty() && revision != o.revision && !o.adopt_any_revision)
        mismatch = fmt::format("it was made by revision {}, this report runs {} (--adopt-any-revision takes it)",
                               revision, o.revision);
      if (!mismatch.empty()) {
        outcomes[i].note = fmt::format("not adopted from {}: {}", run.string(), mismatch);
        continue;
      }
      // A whole copy, its last checkpoint included (what `lcagent eval` opens for the report's episodes).
      const fs::path dest = Path(o.report, j.id);
      fs::remove_all(dest);
      fs::create_directories(dest.parent_path());
      fs::copy(run, dest, fs::copy_options::recursive);
      record(i, JobState::kAdopted, 0, 0, {{"adopted_from", fs::absolute(run).string()}, {"revision", revision}});
      fs::copy_file(json, Path(o.report, j.id, ".json"), fs::copy_options::overwrite_existing);
      outcomes[i].state = JobState::kAdopted;
      outcomes[i].note = "adopted from " + run.string() + " (revision " + revision + ")";
      phase[i] = Phase::kEnded;
      break;
    }
    if (phase[i] == Phase::kPending) to_run_cost += j.cost_s;
  }

  ProgressLine progress("reproduce", o.progress);
  const auto start = std::chrono::steady_clock::now();
  // The ETA counts this call's work only: what a resumed job had done before (its env steps against
  // its budget) is neither left to do nor done now.
  double done_cost = 0, resumed_cost = 0;
  std::vector<double> first_fraction(jobs.size(), 0.0);
  std::vector<Slot> slots;
  std::vector<int> attempts(jobs.size(), 0);
  auto last_elapsed_write = std::chrono::steady_clock::now();
  auto ended = [&](size_t i) { return phase[i] == Phase::kEnded; };
  auto succeeded = [&](size_t i) {
    return ended(i) && outcomes[i].state != JobState::kFailed && outcomes[i].state != JobState::kBlocked;
  };
  auto start_job = [&](size_t i) {
    const Job& j = jobs[i];
    const fs::path dir = Path(o.report, j.id);
    const bool resume = !j.resume_args.empty() &&
                        (j.resume_marker == "." ? fs::exists(dir) && !fs::is_empty(dir) : fs::exists(dir / j.resume_marker));
    if (!resume) {  // a new start: whatever an interrupted attempt left goes
      fs::remove_all(dir);
      fs::create_directories(dir);
      fs::remove(Path(o.report, j.id, ".elapsed"));
    } else if (attempts[i] == 0) {
      // A job resumed from an earlier call: its time counts what that call's runs of it took.
      outcomes[i].wall_s += EarlierSeconds(Path(o.report, j.id, ".elapsed"));
    }
    ++attempts[i];
    const std::vector<std::string> args = ExpandArgs(resume ? j.resume_args : j.args, o.report, j.id, o.assets);
    AppendLine(Path(o.report, j.id, ".log"),
               fmt::format("== {} attempt {}: lcagent {}", NowText(), attempts[i], Join(args, " ")));
    ChildSpec child;
    child.argv = {o.binary};
    child.argv.insert(child.argv.end(), args.begin(), args.end());
    if (!o.assets.empty()) child.env = {"LCAGENT_ASSETS=" + o.assets};
    child.stdout_path = Path(o.report, j.id, ".json.tmp");
    child.stderr_path = Path(o.report, j.id, ".log");
    child.die_with_parent = true;  // a second call never finds a job of a killed runner still writing
    const int64_t before = j.steps > 0 ? LastEnvSteps(dir.string() + "/metrics.csv") : -1;
    const double start_fraction = before > 0 ? std::min(1.0, static_cast<double>(before) / j.steps) : 0.0;
    if (attempts[i] == 1) {
      first_fraction[i] = start_fraction;
      resumed_cost += j.cost_s * start_fraction;
    }
    slots.push_back({i, StartChild(child), std::chrono::steady_clock::now(), attempts[i]});
    phase[i] = Phase::kRunning;
  };
  auto finish = [&](size_t i, JobState state, double wall) {
    phase[i] = Phase::kEnded;
    outcomes[i].state = state;
    outcomes[i].wall_s += wall;
    done_cost += jobs[i].cost_s * (1 - first_fraction[i]);
  };

  for (;;) {
    // Jobs whose inputs failed cannot run.
    for (size_t i = 0; i < jobs.size(); ++i) {
      if (phase[i] != Phase::kPending) continue;
      for (const std::string& a : jobs[i].after) {
        const size_t d = index[a];
        if (ended(d) && !succeeded(d)) {
          finish(i, JobState::kBlocked, 0);
          outcomes[i].note = "blocked: " + a + " failed";
          break;
        }
      }
    }
    // The costliest ready job first (longest processing time first): the long runs start at once
    // and the short ones fill the other cores around them, so the whole ends sooner.
    while (static_cast<int>(slots.size()) < std::max(1, o.parallel)) {
      size_t best = jobs.size();
      for (size_t i = 0; i < jobs.size(); ++i) {
        if (phase[i] != Phase::kPending) continue;
        bool ready = true;
        for (const std::string& a : jobs[i].after) ready &= succeeded(index[a]);
        if (ready && (best == jobs.size() || jobs[i].cost_s > jobs[best].cost_s)) best = i;
      }
      if (best == jobs.size()) break;
      start_job(best);
    }
    if (slots.empty()) break;

    int status = 0;
    const pid_t pid = ::waitpid(-1, &status, WNOHANG);
    if (pid > 0) {
      const auto it = std::find_if(slots.begin(), slots.end(), [&](const Slot& s) { return s.pid == pid; });
      if (it == slots.end()) continue;
      const Slot slot = *it;
      slots.erase(it);
      const size_t i = slot.job;
      const Job& j = jobs[i];
      const double wall = SecondsSince(slot.start);
      const std::string tmp = Path(o.report, j.id, ".json.tmp"), final_json = Path(o.report, j.id, ".json");
      const bool exited = WIFEXITED(status);
      const int code = exited ? WEXITSTATUS(status) : -1;
      fs::remove(Path(o.report, j.id, ".elapsed"));  // its time is in outcomes[i] from now on
      if (exited && code == 0) {
        fs::rename(tmp, final_json);
        finish(i, JobState::kRan, wall);
        record(i, JobState::kRan, outcomes[i].wall_s, attempts[i], {});
      } else if (exited && code == 1 && j.failure_is_result) {
        // The command refused or failed cleanly: that is the measurement.
        const nlohmann::json result = {{"error", Tail(Path(o.report, j.id, ".log"), 1)}, {"exit", code}};
        WriteFileAtomically(tmp, result.dump(2) + "\n");
        fs::rename(tmp, final_json);
        finish(i, JobState::kRan, wall);
        record(i, JobState::kRan, outcomes[i].wall_s, attempts[i], {{"exit", code}});
      } else {
        outcomes[i].wall_s += wall;
        fs::remove(tmp);
        const std::string why = exited ? fmt::format("exit {}", code) : fmt::format("signal {}", WTERMSIG(status));
        progress.Update(fmt::format("{} ended with {} (attempt {} of {}); see {}.log", j.id, why, attempts[i],
                                    o.attempts, Path(o.report, j.id)),
                        true);
        if (attempts[i] < o.attempts) {
          phase[i] = Phase::kPending;  // started again next loop, from its checkpoint when it has one
        } else {
          finish(i, JobState::kFailed, 0);
          log_line(i, JobStateName(JobState::kFailed), outcomes[i].wall_s, attempts[i], o.revision);
          outcomes[i].note = fmt::format("failed ({} after {} attempts): {}", why, attempts[i],
                                         Tail(Path(o.report, j.id, ".log"), 1));
        }
      }
      continue;
    }
    if (pid < 0 && errno != EINTR && errno != ECHILD)
      throw Error(fmt::format("reproduce: waitpid failed: {}", std::strerror(errno)));

    // Progress: ended jobs by their cost, running ones by their env steps where they log them.
    double running_cost = 0;
    std::vector<std::string> running;
    for (const Slot& s : slots) {
      const Job& j = jobs[s.job];
      std::string what = j.id;
      // How far it is: its env steps where it logs them, else its time against its expected cost
      // (never quite done until it ends).
      double fraction = std::min(0.95, SecondsSince(s.start) / std::max(1.0, j.cost_s));
      if (j.steps > 0) {
        const int64_t steps = LastEnvSteps(Path(o.report, j.id) + "/metrics.csv");
        if (steps >= 0) {
          fraction = std::min(1.0, static_cast<double>(steps) / j.steps);
          what += fmt::format(" {}/{} steps", steps, j.steps);
        }
      }
      running_cost += j.cost_s * std::max(0.0, fraction - first_fraction[s.job]);
      running.push_back(what + " " + DurationText(SecondsSince(s.start)));
    }
    size_t n_ended = 0;
    for (size_t i = 0; i < jobs.size(); ++i) n_ended += ended(i);
    progress.Update(fmt::format("{}/{} jobs, running: {}{}", n_ended, jobs.size(), Join(running, "; "),
                                EtaFor(done_cost + running_cost, to_run_cost - resumed_cost, SecondsSince(start),
                                       o.parallel)));
    // What each running job has taken so far, kept for a later call should this one be killed:
    // a resumed job's time is then its whole time, not its last part.
    if (SecondsSince(last_elapsed_write) >= kElapsedEvery_s) {
      last_elapsed_write = std::chrono::steady_clock::now();
      for (const Slot& s : slots)
        WriteFileAtomically(Path(o.report, jobs[s.job].id, ".elapsed"),
                            fmt::format("{:.1f}\n", outcomes[s.job].wall_s + SecondsSince(s.start)));
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(250));
  }
  size_t ran = 0;
  for (const JobOutcome& oc : outcomes) ran += oc.state == JobState::kRan;
  progress.Finish(fmt::format("{} jobs, {} ran in {}", jobs.size(), ran, DurationText(SecondsSince(start))));
  return outcomes;
}

}  // namespace lcagent::reproduce
