// End-to-end tests of the lcagent binary: exit codes, error lines, files written, --json output.
#include <sys/wait.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "cli/run_lcagent.h"
#include "temp_dir.h"

namespace {

using lcagent::testing::RunLcagent;
using lcagent::testing::RunResult;
using lcagent::testing::TempDir;

TEST(CliTest, HelpListsTheSubcommands) {
  const RunResult r = RunLcagent("--help");
  EXPECT_EQ(r.exit_code, 0);
  for (const char* cmd : {"episode", "sparseness", "render", "bench"}) EXPECT_NE(r.out.find(cmd), std::string::npos) << cmd;
}

// --quiet and --verbose belong to every command, before or after its name; together they are refused.
TEST(CliTest, QuietAndVerboseAreFlagsOfEveryCommand) {
  RunResult r = RunLcagent("--quiet plan 'Grasp the red object'", "", /*merge=*/false);
  EXPECT_EQ(r.exit_code, 0) << r.out;
  EXPECT_NE(r.out.find("The robot is grasping the red object"), std::string::npos) << r.out;
  r = RunLcagent("plan 'Grasp the red object' --verbose");
  EXPECT_EQ(r.exit_code, 0) << r.out;
  r = RunLcagent("plan 'Grasp the red object' --quiet --verbose");
  EXPECT_EQ(r.exit_code, 1) << r.out;
  EXPECT_EQ(r.out.rfind("lcagent plan: error: ", 0), 0u) << r.out;
  EXPECT_NE(r.out.find("contradict"), std::string::npos) << r.out;
}

TEST(CliTest, UnknownColourIsOneClearErrorLine) {
  const RunResult r = RunLcagent("sparseness --task 'Grasp the purple object' --steps 10");
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_EQ(r.out.rfind("lcagent sparseness: error: ", 0), 0u) << r.out;
  EXPECT_NE(r.out.find("purple"), std::string::npos);
}

// A misspelt command names the nearest one; a word far from every command names none.
TEST(CliTest, AMisspeltCommandNamesTheNearest) {
  RunResult r = RunLcagent("trian --steps 10");
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_EQ(r.out.rfind("lcagent: error: unknown command 'trian'; did you mean 'train'?", 0), 0u) << r.out;
  r = RunLcagent("--quiet juggle");
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.out.find("unknown command 'juggle' (lcagent --help lists the commands)"), std::string::npos) << r.out;
}

TEST(CliTest, MalformedTaskIsAnError) {
  const RunResult r = RunLcagent("sparseness --task 'Stack the red object' --steps 10");
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.out.find("error: cannot parse task"), std::string::npos) << r.out;
}

TEST(CliTest, ActionOutsideWorkspaceFailsBeforeWritingFrames) {
  const TempDir tmp;
  const std::string dir = tmp / "outside";
  const RunResult r = RunLcagent("render --actions '0.01,0.02;0.5,0' --out " + dir);
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.out.find("outside the workspace"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("--workspace"), std::string::npos) << "the flag that widens it: " << r.out;
  EXPECT_FALSE(std::filesystem::exists(dir + "/step_00_front_left.png"));
}

TEST(CliTest, MalformedActionsAreAnError) {
  const TempDir tmp;
  const RunResult r = RunLcagent("render --actions '0.01;abc' --out " + (tmp / "badactions"));
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.out.find("cannot read action"), std::string::npos) << r.out;
}

TEST(CliTest, MissingEglDriverIsAClearError) {
  // With no EGL vendor library glvnd finds no driver, as on a machine without Mesa's EGL.
  const TempDir tmp;
  const RunResult r = RunLcagent("render --random 1 --no-video --out " + (tmp / "noegl"),
                          "env -u EGL_PLATFORM __EGL_VENDOR_LIBRARY_FILENAMES=/nonexistent.json");
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.out.find("lcagent render: error: rendering:"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("EGL"), std::string::npos) << r.out;
}

TEST(CliTest, RenderWritesFramesVideoAndJson) {
  const TempDir tmp;
  const std::string dir = tmp / "render";
  const RunResult r = RunLcagent("render --task 'Grasp the red object' --random 2 --seed 4 --json --out " + dir, "", false);
  ASSERT_EQ(r.exit_code, 0) << r.out;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_GE(j["steps"].size(), 2u);
  for (const char* f : {"step_00_front_left.png", "step_00_front_right.png", "step_01_both.png", "episode.mp4",
                        "episode.json"}) {
    EXPECT_TRUE(std::filesystem::exists(dir + "/" + f)) << f;
  }
  EXPECT_GT(std::filesystem::file_size(dir + "/episode.mp4"), 1000u);
}

TEST(CliTest, SparsenessJsonIsMachineReadable) {
  const RunResult r = RunLcagent("sparseness --task 'Grasp the red object' --steps 60 --threads 1 --json", "", false);
  ASSERT_EQ(r.exit_code, 0) << r.out;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_GE(j["steps"].get<int>(), 60);
  EXPECT_EQ(j["task"], "Grasp the red object");
  EXPECT_TRUE(j.contains("ci95_low"));
}

}  // namespace

namespace {

TEST(CliVlmTest, UnknownSceneKindIsAnError) {
  const TempDir tmp;
  const RunResult r = RunLcagent("vlm-data --pairs 2 --kind towers --out " + (tmp / "kind.h5"));
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.out.find("unknown scene kind 'towers'"), std::string::npos) << r.out;
}

// Data -> train -> eval end to end on a tiny set: the confusion counts cover every (image, caption)
// pair and agree with the labels' positives.
TEST(CliVlmTest, DataTrainEvalRoundTrip) {
  const TempDir tmp;
  const std::string dir = tmp / "vlm";
  std::filesystem::create_directories(dir);
  ASSERT_EQ(RunLcagent("vlm-data --pairs 24 --seed 3 --threads 1 --out " + dir + "/d.h5").exit_code, 0);
  ASSERT_EQ(RunLcagent("vlm-data --pairs 12 --seed 4 --kind random_policy --threads 1 --out " + dir + "/rp.h5").exit_code, 0);
  ASSERT_EQ(RunLcagent("vlm-train --data " + dir + "/d.h5 --epochs 1 --threads 1 --out " + dir + "/m").exit_code, 0);
  EXPECT_TRUE(std::filesystem::exists(dir + "/m/lcagent.log")) << "vlm-train keeps a log in its directory";
  const RunResult r = RunLcagent("vlm-eval --model " + dir + "/m --data " + dir + "/rp.h5 --json", "", false);
  ASSERT_EQ(r.exit_code, 0) << r.out;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["observations"].get<int>(), 12);
  EXPECT_EQ(j["tp"].get<int>() + j["fp"].get<int>() + j["fn"].get<int>() + j["tn"].get<int>(), 12 * 9);
  EXPECT_EQ(j["per_caption"].size(), 9u);
}

}  // namespace

namespace {

std::string ReadFile(const std::string& path) {
  std::FILE* f = std::fopen(path.c_str(), "rb");
  if (!f) return "";
  std::string s;
  char buf[4096];
  size_t n;
  while ((n = std::fread(buf, 1, sizeof(buf), f)) > 0) s.append(buf, n);
  std::fclose(f);
  return s;
}

// vlm-train --stop-after + --resume gives the same weights file as one uninterrupted run.
TEST(CliVlmTest, TrainResumesFromItsCheckpoint) {
  const TempDir tmp;
  const std::string dir = tmp / "vlm_resume";
  std::filesystem::create_directories(dir);
  ASSERT_EQ(RunLcagent("vlm-data --pairs 24 --seed 3 --threads 1 --out " + dir + "/d.h5").exit_code, 0);
  const std::string train = "vlm-train --data " + dir + "/d.h5 --epochs 2 --threads 1 ";
  ASSERT_EQ(RunLcagent(train + "--out " + dir + "/full").exit_code, 0);
  const RunResult half = RunLcagent(train + "--stop-after 1 --out " + dir + "/part --json", "", false);
  ASSERT_EQ(half.exit_code, 0) << half.out;
  EXPECT_EQ(nlohmann::json::parse(half.out)["epochs_done"].get<int>(), 1);
  EXPECT_TRUE(std::filesystem::exists(dir + "/part/checkpoint/checkpoint.safetensors"));
  const RunResult rest = RunLcagent(train + "--resume " + dir + "/part --out " + dir + "/part --json", "", false);
  ASSERT_EQ(rest.exit_code, 0) << rest.out;
  const auto j = nlohmann::json::parse(rest.out);
  EXPECT_EQ(j["resumed_from_epoch"].get<int>(), 1);
  EXPECT_EQ(j["epochs_done"].get<int>(), 2);
  const std::string a = ReadFile(dir + "/full/model.safetensors"), b = ReadFile(dir + "/part/model.safetensors");
  EXPECT_FALSE(a.empty());
  EXPECT_TRUE(a == b) << "resumed weights differ from the uninterrupted run's";
  // A checkpoint of other settings is refused with the reason.
  const RunResult bad = RunLcagent(train + "--lr 0.01 --resume " + dir + "/part --out " + dir + "/x");
  EXPECT_EQ(bad.exit_code, 1);
  EXPECT_NE(bad.out.find("learning_rate"), std::string::npos) << bad.out;
}

// The from-scratch image tower's size flags reach the saved config (and the weights: a wider,
// shallower model loads back for vlm-eval); an inconsistent size names the field and the flag;
// with --init the architecture is the OpenAI config's, so the flags are refused.
TEST(CliVlmTest, TrainSizesTheImageTower) {
  const TempDir tmp;
  const std::string dir = tmp / "vlm_arch";
  std::filesystem::create_directories(dir);
  ASSERT_EQ(RunLcagent("vlm-data --pairs 8 --seed 3 --threads 1 --out " + dir + "/d.h5").exit_code, 0);
  const std::string train = "vlm-train --data " + dir + "/d.h5 --epochs 1 --threads 1 ";
  const RunResult ok = RunLcagent(train + "--vision-width 48 --vision-heads 3 --vision-layers 1 --patch-size 32 --out " + dir + "/m");
  ASSERT_EQ(ok.exit_code, 0) << ok.out;
  std::ifstream in(dir + "/m/config.json");
  const auto config = nlohmann::json::parse(in);
  EXPECT_EQ(config["constructor_args"]["vision_width"].get<int>(), 48);
  EXPECT_EQ(config["constructor_args"]["vision_layers"].get<int>(), 1);
  EXPECT_EQ(config["constructor_args"]["vision_patch_size"].get<int>(), 32);
  EXPECT_EQ(config["lcagent"]["vision_heads"].get<int>(), 3);
  const RunResult eval = RunLcagent("vlm-eval --model " + dir + "/m --data " + dir + "/d.h5 --json", "", false);
  EXPECT_EQ(eval.exit_code, 0) << eval.out;

  const RunResult patch = RunLcagent(train + "--patch-size 12 --out " + dir + "/p");
  EXPECT_EQ(patch.exit_code, 1);
  EXPECT_NE(patch.out.find("vision_patch_size 12"), std::string::npos) << patch.out;
  EXPECT_NE(patch.out.find("--patch-size"), std::string::npos) << patch.out;
  const RunResult heads = RunLcagent(train + "--vision-width 64 --vision-heads 3 --out " + dir + "/h");
  EXPECT_EQ(heads.exit_code, 1);
  EXPECT_NE(heads.out.find("not divisible by vision_heads 3"), std::string::npos) << heads.out;
  const RunResult init = RunLcagent(train + "--init clip.safetensors --vision-layers 4 --out " + dir + "/i");
  EXPECT_EQ(init.exit_code, 1);
  EXPECT_NE(init.out.find("--init-config's"), std::string::npos) << init.out;
  EXPECT_FALSE(std::filesystem::exists(dir + "/p/model.safetensors"));
}

// vlm-data writes the scenes' states, so vlm-train's auxiliary state loss runs on its files and
// reports the loss in metrics.json.
TEST(CliVlmTest, TrainWithTheStateLoss) {
  const TempDir tmp;
  const std::string dir = tmp / "vlm_state_loss";
  std::filesystem::create_directories(dir);
  ASSERT_EQ(RunLcagent("vlm-data --pairs 8 --seed 3 --threads 1 --out " + dir + "/d.h5").exit_code, 0);
  const RunResult r = RunLcagent("vlm-train --data " + dir + "/d.h5 --epochs 2 --threads 1 --state-loss 0.1 --out " +
                                 dir + "/m --json", "", false);
  ASSERT_EQ(r.exit_code, 0) << r.out;
  std::ifstream in(dir + "/m/metrics.json");
  const auto metrics = nlohmann::json::parse(in);
  EXPECT_EQ(metrics["state_loss_weight"].get<double>(), 0.1);
  ASSERT_EQ(metrics["history"].size(), 2u);
  EXPECT_GT(metrics["history"][0]["train_state_loss"].get<double>(), 0.0);
  const RunResult bad = RunLcagent("vlm-train --data " + dir + "/d.h5 --state-loss -1 --out " + dir + "/x");
  EXPECT_NE(bad.exit_code, 0);
  EXPECT_NE(bad.out.find("--state-loss"), std::string::npos) << bad.out;
}

// A tiny data-size study: CSV columns, one row per size, per-caption rows, the plot command, the models,
// and a --resume that reuses the data and reads the finished sizes back.
TEST(CliVlmTest, StudyWritesCsvPlotCommandAndModels) {
  const TempDir tmp;
  const std::string dir = tmp / "vlm_study";
  const std::string args = "vlm-study --sizes 40,20 --heldout 40 --min-epochs 1 --min-samples 200 --evals 1 --threads 1 "
                           "--out " + dir;
  const RunResult r = RunLcagent(args + " --json", "", false);
  ASSERT_EQ(r.exit_code, 0) << r.out;
  const auto j = nlohmann::json::parse(r.out);
  ASSERT_EQ(j["rows"].size(), 2u);
  EXPECT_EQ(j["rows"][0]["size"].get<int>(), 20);
  EXPECT_EQ(j["rows"][0]["epochs"].get<int>(), 10);  // ceil(200 / 20)
  EXPECT_EQ(j["rows"][1]["samples_seen"].get<int>(), 200);
  const std::string csv = ReadFile(dir + "/study.csv");
  EXPECT_EQ(csv.rfind("size,epochs,samples_seen,precision,recall,tp,fp,fn,tn,heldout_samples,train_samples_per_s,"
                      "train_seconds,wall_seconds\n20,10,200,", 0), 0u) << csv;
  EXPECT_NE(csv.find("\n40,5,200,"), std::string::npos) << csv;
  const std::string per = ReadFile(dir + "/study_per_caption.csv");
  EXPECT_EQ(std::count(per.begin(), per.end(), '\n'), 1 + 2 * 9) << per;
  EXPECT_EQ(per.rfind("size,caption,tp,fp,fn,tn,precision,recall\n", 0), 0u);
  // The figure is matplotlib's (scripts/plot_vlm_study.py), drawn from the CSV above: the study
  // names the command that draws it, and the script it names is in the tree.
  EXPECT_EQ(j["plot_command"].get<std::string>(),
            "python3 scripts/plot_vlm_study.py " + dir + "/study.csv " + dir + "/study.png");
  EXPECT_TRUE(std::filesystem::exists(std::string(LCAGENT_ASSET_DIR) + "/../scripts/plot_vlm_study.py"));
  EXPECT_TRUE(std::filesystem::exists(dir + "/model_20/model.safetensors"));
  EXPECT_TRUE(std::filesystem::exists(dir + "/model_40/config.json"));
  const auto config = nlohmann::json::parse(ReadFile(dir + "/config.json"));
  EXPECT_EQ(config["seed"].get<int>(), 7);
  EXPECT_EQ(config["heldout_seed"].get<int>(), 101);
  // Again with --resume: nothing is rendered or trained, the figures are the same.
  const RunResult again = RunLcagent(args + " --resume");
  ASSERT_EQ(again.exit_code, 0) << again.out;
  EXPECT_NE(again.out.find("reusing held-out set"), std::string::npos) << again.out;
  EXPECT_NE(again.out.find("reusing training set"), std::string::npos) << again.out;
  EXPECT_NE(again.out.find("finished before"), std::string::npos) << again.out;
  EXPECT_EQ(ReadFile(dir + "/study.csv"), csv);
  // Another image-tower size is another study: refused, naming the setting.
  const RunResult deeper = RunLcagent(args + " --resume --vision-layers 4");
  EXPECT_EQ(deeper.exit_code, 1);
  EXPECT_NE(deeper.out.find("vision_layers = 3 but this run 4"), std::string::npos) << deeper.out;
  // A study written before the size flags existed (no size keys) resumes as the default size.
  auto old_config = nlohmann::json::parse(ReadFile(dir + "/config.json"));
  for (const char* key : {"vision_width", "vision_layers", "vision_heads", "patch_size"}) {
    ASSERT_TRUE(old_config.contains(key)) << key;
    old_config.erase(key);
  }
  std::ofstream(dir + "/config.json") << old_config.dump(1) << "\n";
  const RunResult old = RunLcagent(args + " --resume");
  ASSERT_EQ(old.exit_code, 0) << old.out;
  EXPECT_NE(old.out.find("finished before"), std::string::npos) << old.out;
  EXPECT_EQ(ReadFile(dir + "/study.csv"), csv);
}

TEST(CliVlmTest, StudyRejectsBadSizes) {
  for (const char* sizes : {"20,abc", "0", "20,,40", "20,-5", "1e3"}) {
    const TempDir tmp;
    const RunResult r = RunLcagent(std::string("vlm-study --sizes ") + sizes + " --out " + (tmp / "vlm_study_bad"));
    EXPECT_EQ(r.exit_code, 1) << sizes;
    EXPECT_EQ(r.out.rfind("lcagent vlm-study: error: --sizes: '", 0), 0u) << r.out;
    EXPECT_NE(r.out.find("is not a positive integer"), std::string::npos) << r.out;
  }
}

}  // namespace
