#include "reproduce/reproduce.h"

#include <chrono>
#include <filesystem>
#include <sstream>

#include <fmt/format.h>
#include <toml++/toml.h>

#include "core/error.h"
#include "core/files.h"
#include "core/text.h"
#include "reproduce/report_writer.h"

namespace lcagent::reproduce {

namespace fs = std::filesystem;

namespace {

// REPORT/bin: the binary, the SentencePiece shim beside it, the assets and the revision, copied at
// the first call (into bin.tmp, renamed whole) and kept after. Returns the pinned revision.
std::string Pin(const ReproduceOptions& o) {
  const fs::path bin = fs::path(o.out) / "bin";
  if (!fs::exists(bin / "REVISION")) {
    const fs::path tmp = fs::path(o.out) / "bin.tmp";
    fs::remove_all(tmp);
    fs::create_directories(tmp);
    fs::copy_file(o.binary, tmp / "lcagent");
    const fs::path shim = fs::path(o.binary).parent_path() / "liblcagent_sentencepiece.so";
    if (fs::exists(shim)) fs::copy_file(shim, tmp / shim.filename());
    fs::copy(o.assets, tmp / "assets", fs::copy_options::recursive);
    WriteTextFile((tmp / "REVISION").string(), o.revision + "\n");
    fs::remove_all(bin);
    fs::rename(tmp, bin);
  }
  return Trim(ReadTextFile((bin / "REVISION").string()));
}

}  // namespace

std::string SettingsToml(const ReproduceOptions& o, const std::string& pinned_revision) {
  toml::table t;
  t.insert("scale", ScaleName(o.plan.scale));
  t.insert("seeds", static_cast<int64_t>(SeedCount(o.plan)));
  toml::array stages;
  for (const std::string& s : o.only) stages.push_back(s);
  t.insert("only", stages);
  t.insert("parallel", static_cast<int64_t>(o.parallel));
  toml::array adopt;
  for (const AdoptSource& a : o.adopt) adopt.push_back(a.prefix.empty() ? a.dir : a.prefix + "=" + a.dir);
  t.insert("adopt", adopt);
  t.insert("adopt_any_revision", o.adopt_any_revision);
  t.insert("revision", pinned_revision);
  t.insert("caller_revision", o.revision);
  std::ostringstream out;
  out << "# lcagent reproduce: the settings of the last call in this directory\n" << t << "\n";
  return out.str();
}

ReproduceResult Reproduce(const ReproduceOptions& o) {
  const auto start = std::chrono::steady_clock::now();
  ReproduceResult r;
  r.jobs = PlanJobs(o.plan, o.only);
  if (r.jobs.empty()) throw Error("reproduce: the chosen stages have no jobs at this scale (--full has them all)");
  if (fs::exists(o.out) && !fs::is_empty(o.out) && !fs::exists(fs::path(o.out) / "reproduction.json"))
    throw Error("reproduce: " + o.out + " holds other files and is not a reproduction (no reproduction.json); give a "
                "new directory to --out, or the --out of an earlier reproduction to continue it");
  // Locked before anything is written: a second reproduction here is refused before it changes
  // the first one's settings or plan. The plan is checked here too, for the same reason.
  const ReportLock lock(o.out);
  CheckPlan(r.jobs, o.out);
  r.pinned_revision = Pin(o);
  WriteFileAtomically((fs::path(o.out) / "reproduce.toml").string(), SettingsToml(o, r.pinned_revision));
  WriteFileAtomically((fs::path(o.out) / "machine.json").string(), o.machine.dump(2) + "\n");
  nlohmann::json plan = {{"scale", ScaleName(o.plan.scale)}, {"seeds", SeedCount(o.plan)},
                         {"revision", r.pinned_revision}, {"stages", nlohmann::json::array()}};
  for (const StageSpec& s : AllStages()) {
    nlohmann::json stage = {{"name", s.name}, {"claim", s.claim}, {"jobs", nlohmann::json::array()}};
    for (const Job& j : r.jobs)
      if (j.stage == s.name) stage["jobs"].push_back({{"id", j.id}, {"args", j.args}, {"cost_s", j.cost_s}});
    if (!stage["jobs"].empty()) plan["stages"].push_back(stage);
  }
  WriteFileAtomically((fs::path(o.out) / "reproduction.json").string(), plan.dump(2) + "\n");

  RunnerOptions run;
  run.report = fs::absolute(o.out).string();
  run.binary = (fs::absolute(o.out) / "bin" / "lcagent").string();
  run.assets = (fs::absolute(o.out) / "bin" / "assets").string();
  run.revision = r.pinned_revision;
  run.parallel = o.parallel;
  run.progress = o.progress;
  run.adopt = o.adopt;
  run.adopt_any_revision = o.adopt_any_revision;
  r.outcomes = RunJobs(r.jobs, run, lock);
  if (o.write_report) {
    ReportOptions report;
    report.reproduction = true;
    report.quiet = !o.progress;
    report.binary = run.binary;
    r.report_html = WriteReport(run.report, report);
  }
  r.wall_s = SecondsSince(start);
  return r;
}

}  // namespace lcagent::reproduce
