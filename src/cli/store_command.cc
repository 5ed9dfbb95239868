// `lcagent store info|verify|export STORE`: what a lifelong store holds (store/lifelong_store.h),
// whether every shard is sound, and one robomimic file of all its demos.
#include <memory>
#include <sstream>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "cli/commands.h"
#include "core/caption.h"
#include "core/error.h"
#include "store/lifelong_store.h"

namespace lcagent::cli {
namespace {

// "12.3 MB", "512 B": sizes for people.
std::string Bytes(double b) {
  const char* units[] = {"B", "kB", "MB", "GB", "TB"};
  int u = 0;
  while (b >= 1000 && u < 4) {
    b /= 1000;
    ++u;
  }
  return u == 0 ? fmt::format("{:.0f} B", b) : fmt::format("{:.1f} {}", b, units[u]);
}

void Info(const std::string& dir, const GlobalOptions& global) {
  const store::LifelongStore store = store::LifelongStore::OpenReadOnly(dir);
  const store::StoreSummary s = store.Summarize();
  const store::StoreMeta& meta = store.meta();
  const bool images = !meta.cameras.empty();
  const double per_step = s.samples > 0 ? static_cast<double>(s.bytes) / s.samples : 0.0;
  nlohmann::json tasks = nlohmann::json::object();
  std::ostringstream human;
  human << fmt::format("store {} ({} version {})\n", dir, store::kStoreFormat, store::kStoreVersion);
  human << fmt::format("  shards          {}\n", s.shards);
  if (s.unreadable_shards > 0) {
    human << fmt::format("  unreadable      {} (not counted below; `lcagent store verify {}` says why)\n",
                         s.unreadable_shards, dir);
  }
  human << fmt::format("  episodes        {}\n  samples         {} (actions)\n  observations    {}\n", s.demos,
                       s.samples, s.observations);
  human << fmt::format("  bytes           {} ({} per stored step)\n", Bytes(static_cast<double>(s.bytes)),
                       s.samples > 0 ? Bytes(per_step) : "-");
  human << "  images          "
        << (images ? fmt::format("on ({}, {}x{})", fmt::join(meta.cameras, ", "), meta.image_width, meta.image_height)
                   : std::string("off"))
        << "\nepisodes per task (solved: its own env reward came):\n";
  for (const auto& [task, n] : s.demos_per_task) {
    const auto solved = s.solved_per_task.count(task) ? s.solved_per_task.at(task) : 0;
    tasks[task] = {{"episodes", n}, {"solved", solved}};
    human << fmt::format("  {:>8}  ({} solved)  {}\n", n, solved, task);
  }
  nlohmann::json captions = nlohmann::json::object();
  human << "observations per caption (the annotator's truth):\n";
  for (int c = 0; c < kNumCaptions; ++c) {
    const std::string text = CaptionText(AllCaptions()[c]);
    captions[text] = s.caption_observations[c];
    human << fmt::format("  {:>8}  {}\n", s.caption_observations[c], text);
  }
  const nlohmann::json j = {{"store", dir},
                            {"format", store::kStoreFormat},
                            {"version", store::kStoreVersion},
                            {"shards", s.shards},
                            {"unreadable_shards", s.unreadable_shards},
                            {"episodes", s.demos},
                            {"samples", s.samples},
                            {"observations", s.observations},
                            {"bytes", s.bytes},
                            {"bytes_per_step", s.samples > 0 ? nlohmann::json(per_step) : nlohmann::json(nullptr)},
                            {"images", images},
                            {"cameras", meta.cameras},
                            {"tasks", tasks},
                            {"captions", captions}};
  PrintResult(global, j, human.str());
}

void Verify(const std::string& dir, const GlobalOptions& global) {
  const store::LifelongStore store = store::LifelongStore::OpenReadOnly(dir);
  const std::vector<std::string> problems = store.Verify();
  const size_t shards = store.Shards().size();
  std::string human;
  for (const std::string& p : problems) human += p + "\n";
  if (problems.empty()) human = fmt::format("store {}: {} shards, no problems\n", dir, shards);
  PrintResult(global, {{"store", dir}, {"shards", shards}, {"problems", problems}}, human);
  if (!problems.empty()) {
    // The exit status says it: scripts and CI stop on a damaged store.
    throw Error(
        fmt::format("{} problem{} in store {} (listed above); a damaged shard can be moved out of its shards/ "
                    "directory to drop it",
                    problems.size(), problems.size() == 1 ? "" : "s", dir));
  }
}

void Export(const std::string& dir, const std::string& out, const GlobalOptions& global) {
  const store::LifelongStore store = store::LifelongStore::OpenReadOnly(dir);
  int64_t demos = 0, samples = 0;
  for (const store::ShardInfo& shard : store.Shards()) {
    demos += shard.demos;
    samples += shard.samples;
  }
  store.Export(out);
  PrintResult(global, {{"store", dir}, {"out", out}, {"demos", demos}, {"samples", samples}},
              fmt::format("exported {} demos ({} samples) of {} to {} (robomimic layout)\n", demos, samples, dir, out));
}

}  // namespace

void AddStoreCommand(CLI::App& app, const GlobalOptions& global) {
  struct Options {
    std::string store;
    std::string out;
  };
  auto opt = std::make_shared<Options>();
  CLI::App* sub = app.add_subcommand("store", "The lifelong store of every episode: info, verify, export");
  sub->require_subcommand(1);

  CLI::App* info =
      sub->add_subcommand("info", "Shards, episodes, samples, episodes per task, captions, bytes per step");
  info->add_option("store", opt->store, "Store directory")->required();
  AddJsonFlag(*info, global);
  info->callback([opt, &global] { Info(opt->store, global); });

  CLI::App* verify = sub->add_subcommand(
      "verify", "Re-check every shard (shapes, types, checksums, embeddings); exit status 1 when a problem is found");
  verify->add_option("store", opt->store, "Store directory")->required();
  AddJsonFlag(*verify, global);
  verify->callback([opt, &global] { Verify(opt->store, global); });

  CLI::App* exp = sub->add_subcommand("export", "Write every demo into one robomimic .hdf5 (demo_0 .. demo_{n-1})");
  exp->add_option("store", opt->store, "Store directory")->required();
  exp->add_option("out", opt->out, "Output .hdf5 file")->required();
  AddJsonFlag(*exp, global);
  exp->callback([opt, &global] { Export(opt->store, opt->out, global); });
}

}  // namespace lcagent::cli
