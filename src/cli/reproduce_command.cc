// `lcagent reproduce`: every experiment of the paper into one report directory (reproduce/), and
// `lcagent report DIR`: the same kind of page for one run, skills or curriculum directory.
#include <sys/utsname.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <map>
#include <memory>
#include <thread>

#include <fmt/format.h>
#include <mujoco/mujoco.h>
#include <nlohmann/json.hpp>
#include <torch/version.h>

#include "cli/commands.h"
#include "cli/revision.h"
#include "core/assets.h"
#include "core/error.h"
#include "core/files.h"
#include "core/progress.h"
#include "core/text.h"
#include "env/renderer.h"
#include "reproduce/report_writer.h"
#include "reproduce/reproduce.h"

namespace lcagent::cli {

namespace {

// What the report says about the machine that ran it.
nlohmann::json MachineInfo() {
  nlohmann::json m;
  m["cores"] = std::thread::hardware_concurrency();
  m["memory_gib"] = static_cast<double>(::sysconf(_SC_PHYS_PAGES)) * ::sysconf(_SC_PAGE_SIZE) / (1u << 30);
  std::ifstream cpuinfo("/proc/cpuinfo");
  for (std::string line; std::getline(cpuinfo, line);) {
    if (line.rfind("model name", 0) == 0 && line.find(':') != std::string::npos) {
      m["cpu"] = Trim(line.substr(line.find(':') + 1));
      break;
    }
  }
  utsname u{};
  if (::uname(&u) == 0) m["os"] = fmt::format("{} {} {}", u.sysname, u.release, u.machine);
  m["libtorch"] = TORCH_VERSION;
  m["mujoco"] = mj_versionString();
  try {  // the Mesa version is in the GL version string of a rendering context
    char error[1000] = "";
    std::unique_ptr<mjModel, void (*)(mjModel*)> model(
        mj_loadXML(AssetPath("stack_scene.xml").c_str(), nullptr, error, sizeof(error)), mj_deleteModel);
    if (model) {
      Renderer renderer(model.get());
      m["egl_vendor"] = renderer.Vendor();
      m["gl_version"] = renderer.GlVersion();
    }
  } catch (const Error& e) {
    m["gl_version"] = std::string("unavailable: ") + e.what();
  }
  return m;
}

}  // namespace

void AddReproduceCommand(CLI::App& app, const GlobalOptions& global) {
  struct Options {
    bool quick = false, full = false, dry_run = false, any_revision = false, no_report = false;
    std::string only, out;
    int seeds = 0, parallel = 2;
    std::vector<std::string> adopt;
  };
  auto opt = std::make_shared<Options>();
  CLI::App* sub = app.add_subcommand(
      "reproduce",
      "Run the paper's experiments (sparseness, the VLM study, exploration with three policy heads, reuse, skills "
      "and scheduling, imitation) into one directory, resumable, then write REPORT/report.md and report.html with a "
      "verdict per claim");
  auto* quick = sub->add_flag("--quick", opt->quick,
                              "Minutes on a 2-core laptop (the default): ours against the baseline with the pointer "
                              "head on stack and Triple Stack, reuse, one command scheduled with the shipped skills, "
                              "one hand video imitated");
  sub->add_flag("--full", opt->full, "The paper's scale: every head and seed, the VLM study, the imitation VLM trained "
                                     "(~20 h of jobs, ~10 h on 2 cores two at a time; stop it and call again to continue)")
      ->excludes(quick);
  sub->add_option("--only", opt->only, "Stages to run, separated by ',' (default all): " + [] {
    std::vector<std::string> names;
    for (const auto& s : reproduce::AllStages()) names.emplace_back(s.name);
    return Join(names, ", ");
  }());
  sub->add_option("--seeds", opt->seeds, "Seeds of the learning runs (default: quick 1, full 3)")
      ->check(CLI::PositiveNumber);
  sub->add_option("--out", opt->out, "Report directory (created; call again with the same flags to continue it)")
      ->required();
  sub->add_option("--parallel", opt->parallel, "Jobs at a time (each uses about one core)")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
  sub->add_option("--adopt", opt->adopt,
                  "Take finished runs from DIR (or PREFIX=DIR: jobs under PREFIX, e.g. explore/grid=runs/regime) "
                  "instead of running them, when their config.json matches the job's");
  sub->add_flag("--adopt-any-revision", opt->any_revision,
                "Adopt runs made by another revision of lcagent too (the report names their revision)");
  sub->add_flag("--dry-run", opt->dry_run, "List the jobs, their commands and expected time, and exit");
  sub->add_flag("--no-report", opt->no_report, "Run the jobs only (lcagent report REPORT writes the pages later)");
  AddJsonFlag(*sub, global);
  sub->callback([opt, &global] {
    reproduce::ReproduceOptions o;
    o.out = opt->out;
    o.plan.scale = opt->full ? reproduce::Scale::kFull : reproduce::Scale::kQuick;
    o.plan.seeds = opt->seeds;
    o.only = reproduce::ParseStageList(opt->only);
    o.parallel = opt->parallel;
    for (const std::string& a : opt->adopt) o.adopt.push_back(reproduce::ParseAdoptSource(a));
    o.adopt_any_revision = opt->any_revision;
    o.progress = !global.quiet;
    o.write_report = !opt->no_report;
    o.revision = BuildRevision();
    if (opt->dry_run) {
      const std::vector<reproduce::Job> jobs = reproduce::PlanJobs(o.plan, o.only);
      nlohmann::json list = nlohmann::json::array();
      std::string human;
      double total = 0;
      for (const auto& j : jobs) {
        total += j.cost_s;
        list.push_back({{"id", j.id}, {"stage", j.stage}, {"args", j.args}, {"cost_s", j.cost_s}, {"after", j.after}});
        human += fmt::format("{:<16} {:<56} ~{:>7}  lcagent {}\n", j.stage, j.id, DurationText(j.cost_s),
                             Join(j.args, " "));
      }
      human += fmt::format("{} jobs, ~{} of work on a 2-core machine (~{} with {} at a time)\n", jobs.size(),
                           DurationText(total), DurationText(total / std::max(1, o.parallel)), o.parallel);
      PrintResult(global, {{"scale", reproduce::ScaleName(o.plan.scale)}, {"jobs", list}, {"cost_s", total}}, human);
      return;
    }
    o.binary = reproduce::SelfBinary();
    o.assets = AssetDir();
    o.machine = MachineInfo();
    const reproduce::ReproduceResult r = reproduce::Reproduce(o);
    nlohmann::json outcomes = nlohmann::json::array();
    int failed = 0;
    std::string human;
    std::map<std::string, int> counts;
    for (const auto& oc : r.outcomes) {
      outcomes.push_back({{"id", oc.id}, {"state", reproduce::JobStateName(oc.state)}, {"wall_s", oc.wall_s},
                          {"note", oc.note}});
      ++counts[reproduce::JobStateName(oc.state)];
      const bool bad = oc.state == reproduce::JobState::kFailed || oc.state == reproduce::JobState::kBlocked;
      failed += bad;
      if (bad || (!oc.note.empty() && oc.state != reproduce::JobState::kDoneBefore))
        human += fmt::format("  {}: {}\n", oc.id, oc.note);
    }
    std::vector<std::string> summary;
    for (const auto& [state, n] : counts) summary.push_back(fmt::format("{} {}", n, state));
    const std::string& report = r.report_html;  // "" with --no-report
    const std::string md = (std::filesystem::path(o.out) / "report.md").string();
    std::string verdicts;
    if (!report.empty() && std::filesystem::exists(std::filesystem::path(o.out) / "verdicts.txt"))
      verdicts = ReadTextFile((std::filesystem::path(o.out) / "verdicts.txt").string());
    human = fmt::format("reproduce {} ({} jobs: {}) in {}, revision {}\n", o.out, r.jobs.size(), Join(summary, ", "),
                        DurationText(r.wall_s), r.pinned_revision) +
            human + verdicts +
            (report.empty() ? "" : fmt::format("the report: {} (and {})\n", report, md));
    PrintResult(global,
                {{"out", o.out}, {"revision", r.pinned_revision}, {"wall_s", r.wall_s}, {"jobs", outcomes},
                 {"report", report}},
                human);
    if (failed) throw Error(fmt::format("{} jobs failed or were blocked (listed above; their logs are REPORT/<id>.log); "
                                        "call again to retry them",
                                        failed));
  });
}

void AddReportCommand(CLI::App& app, const GlobalOptions& global) {
  auto dir = std::make_shared<std::string>();
  auto options = std::make_shared<reproduce::ReportOptions>();
  CLI::App* sub = app.add_subcommand(
      "report",
      "Write DIR/report.html (one self-contained page: curves, plan, per-round figures, episodes as video) and "
      "DIR/report.md for a run, skills, curriculum or reproduction directory");
  sub->add_option("dir", *dir, "The directory (lcagent train, train-skills, curriculum or reproduce --out)")
      ->required()
      ->check(CLI::ExistingDirectory);
  sub->add_option("--docs", options->docs_dir,
                  "A reproduction's directory only: also write DOCS/reproduction.md, the manual's results page, with "
                  "its figures beside it (e.g. --docs docs/results)");
  sub->add_option("--readme", options->readme,
                  "A reproduction's directory only: rewrite FILE's region between the lines `<!-- verdicts: lcagent "
                  "reproduce SCALE, begin ... -->` and `<!-- verdicts: lcagent reproduce SCALE, end -->` with the "
                  "verdict table, the command, the dates and the time per stage (linked to --docs's page)")
      ->check(CLI::ExistingFile);
  sub->callback([dir, options, &global] {
    options->reproduction = std::filesystem::exists(std::filesystem::path(*dir) / "reproduction.json");
    if ((!options->docs_dir.empty() || !options->readme.empty()) && !options->reproduction)
      throw Error(*dir + " is not a reproduction (no reproduction.json): --docs and --readme write a reproduction's "
                  "results page and verdicts");
    options->quiet = global.quiet;
    options->binary = reproduce::SelfBinary();
    const std::string html = reproduce::WriteReport(*dir, *options);
    PrintResult(global, {{"report", html}}, "the report: " + html + "\n");
  });
}

}  // namespace lcagent::cli
