// The data-size study's driver on synthetic data written where the study looks for its renders
// (with the attributes of the renders it wants), so nothing is rendered and the models are tiny.
#include "vlm/vlm_study.h"

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "core/caption.h"
#include "error_of.h"
#include "temp_dir.h"
#include "vlm/render_dataset.h"
#include "vlm/synthetic_data.h"

namespace lcagent::vlm {
namespace {

using ::testing::HasSubstr;
using lcagent::testing::ErrorOf;
using lcagent::testing::TempDir;

std::string ReadAll(const std::string& path) {
  std::ifstream in(path);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// Writes `pairs` synthetic samples (16x16 views, all nine captions: the squares' six plus three
// never true) as the study's file for renders of `seed`.
void WriteStudyData(const std::string& path, uint64_t seed, int64_t pairs) {
  VlmDataSpec spec;
  spec.seed = seed;
  spec.pairs = pairs;
  const VlmDataset squares = SyntheticSquares(static_cast<int>(pairs), 16, static_cast<unsigned>(seed));
  std::vector<std::string> captions;
  for (const Caption& c : AllCaptions()) captions.push_back(CaptionText(c));
  const torch::Tensor labels =
      torch::cat({squares.labels, torch::zeros({pairs, int64_t(captions.size()) - squares.labels.size(1)}, torch::kUInt8)}, 1);
  VlmDatasetWriter w(path, captions, 2, 16, 16, VlmDataAttributes(spec));
  w.Append(squares.images, labels);
  w.Close();
  ASSERT_TRUE(VlmDatasetMatches(path, spec));
}

// Two sizes, one evaluation each, a ViT of one block over 8x8 patches, in `out` (created here).
VlmStudyConfig TinyStudy(const std::string& out) {
  VlmStudyConfig c;
  c.out = out;
  c.sizes = {16, 8};
  c.heldout = 16;
  c.min_epochs = 1;
  c.min_samples = 32;
  c.evals = 1;
  c.threads = 1;
  c.progress = false;
  c.model.vision_width = 32, c.model.vision_layers = 1, c.model.vision_heads = 2, c.model.patch_size = 8;
  std::filesystem::create_directories(c.out);
  WriteStudyData(c.out + "/heldout_16.h5", c.heldout_seed, 16);
  WriteStudyData(c.out + "/train_16.h5", c.seed, 16);
  return c;
}

// Collects the log lines in one string.
struct Log {
  std::string text;
  StudyLog fn() {
    return [this](const std::string& line) { text += line + "\n"; };
  }
};

TEST(VlmStudyTest, EpochsGiveSmallSetsEnoughSamples) {
  VlmStudyConfig c;
  c.min_epochs = 1, c.min_samples = 200;
  EXPECT_EQ(StudyEpochs(c, 20), 10);
  EXPECT_EQ(StudyEpochs(c, 40), 5);
  EXPECT_EQ(StudyEpochs(c, 30), 7);  // ceil
  c.min_epochs = 40;
  EXPECT_EQ(StudyEpochs(c, 20), 40);
}

TEST(VlmStudyTest, TrainsEverySizeWritesCsvsAndResumes) {
  const TempDir tmp;
  const VlmStudyConfig cfg = TinyStudy(tmp / "study");
  Log log;
  const VlmStudyResult r = RunVlmStudy(cfg, log.fn());
  EXPECT_THAT(log.text, HasSubstr("reusing held-out set"));
  EXPECT_THAT(log.text, HasSubstr("reusing training set"));
  ASSERT_EQ(r.rows.size(), 2u);
  EXPECT_EQ(r.rows[0].size, 8);
  EXPECT_EQ(r.rows[0].epochs, 4);  // ceil(32 / 8)
  EXPECT_EQ(r.rows[0].samples_seen, 32);
  EXPECT_EQ(r.rows[1].size, 16);
  EXPECT_EQ(r.rows[1].epochs, 2);
  EXPECT_EQ(r.heldout_samples, 16);
  EXPECT_EQ(r.captions.size(), std::size_t(kNumCaptions));
  for (const VlmStudyRow& row : r.rows) {
    EXPECT_EQ(row.heldout_samples, 16);
    EXPECT_EQ(row.heldout.tp + row.heldout.fp + row.heldout.fn + row.heldout.tn, 16 * kNumCaptions);
    EXPECT_EQ(row.heldout.per_caption.size(), std::size_t(kNumCaptions));
  }
  const std::string csv = ReadAll(r.csv_path);
  EXPECT_EQ(r.csv_path, cfg.out + "/study.csv");
  EXPECT_EQ(csv.rfind("size,epochs,samples_seen,precision,recall,tp,fp,fn,tn,heldout_samples,train_samples_per_s,"
                      "train_seconds,wall_seconds\n8,4,32,", 0), 0u) << csv;
  EXPECT_THAT(csv, HasSubstr("\n16,2,32,"));
  const std::string per = ReadAll(r.per_caption_csv_path);
  EXPECT_EQ(std::count(per.begin(), per.end(), '\n'), 1 + 2 * kNumCaptions) << per;
  EXPECT_TRUE(std::filesystem::exists(cfg.out + "/model_8/model.safetensors"));
  const nlohmann::json metrics = nlohmann::json::parse(ReadAll(cfg.out + "/model_16/metrics.json"));
  EXPECT_TRUE(metrics.at("complete").get<bool>());
  EXPECT_EQ(StudyRowFromJson(metrics).heldout.per_caption, r.rows[1].heldout.per_caption);
  const nlohmann::json config = nlohmann::json::parse(ReadAll(cfg.out + "/config.json"));
  EXPECT_EQ(config.at("epochs_per_size").at("8"), 4);
  EXPECT_EQ(config.at("sizes"), nlohmann::json({8, 16}));

  // Again with resume: every size is read back, the CSV is the same.
  VlmStudyConfig again = cfg;
  again.resume = true;
  Log log2;
  const VlmStudyResult r2 = RunVlmStudy(again, log2.fn());
  EXPECT_THAT(log2.text, HasSubstr("size 8 (1/2): finished before"));
  EXPECT_THAT(log2.text, HasSubstr("size 16 (2/2): finished before"));
  EXPECT_EQ(ReadAll(r2.csv_path), csv);
  EXPECT_EQ(r2.rows[1].heldout.tp, r.rows[1].heldout.tp);

  // Another image tower is another study: refused, naming the setting.
  again.model.vision_layers = 2;
  EXPECT_THAT(ErrorOf([&] { RunVlmStudy(again, log2.fn()); }), HasSubstr("vision_layers = 1 but this run 2"));
}

// A size with a checkpoint but no metrics.json (killed before it finished) continues from the
// checkpoint instead of training again; here the checkpoint is the last epoch's, so the figures
// are those of the uninterrupted study.
TEST(VlmStudyTest, PartlyTrainedSizeContinuesFromItsCheckpoint) {
  const TempDir tmp;
  VlmStudyConfig cfg = TinyStudy(tmp / "study_ckpt");
  cfg.sizes = {8};
  WriteStudyData(cfg.out + "/train_8.h5", cfg.seed, 8);  // the study reads train_<largest size>.h5
  cfg.evals = 4;  // epochs 4, evaluated and checkpointed every epoch
  Log log;
  const VlmStudyResult whole = RunVlmStudy(cfg, log.fn());
  std::filesystem::remove(cfg.out + "/model_8/metrics.json");
  cfg.resume = true;
  const VlmStudyResult resumed = RunVlmStudy(cfg, log.fn());
  EXPECT_THAT(log.text, HasSubstr("(resuming from its checkpoint)"));
  ASSERT_EQ(resumed.rows.size(), 1u);
  EXPECT_EQ(resumed.rows[0].heldout.per_caption, whole.rows[0].heldout.per_caption);
  EXPECT_EQ(resumed.rows[0].epochs, 4);
}

TEST(VlmStudyTest, ResumeCheckFillsOldModelKeysAndNamesTheDifference) {
  VlmStudyConfig c;
  const nlohmann::json now = StudySettingsJson(c);
  nlohmann::json old = now;
  for (const char* key : {"vision_width", "vision_layers", "vision_heads", "patch_size"}) old.erase(key);
  EXPECT_EQ(ErrorOf([&] { CheckStudyResumable(old, now, "config.json"); }), "");
  c.model.vision_layers = 4;
  EXPECT_THAT(ErrorOf([&] { CheckStudyResumable(old, StudySettingsJson(c), "config.json"); }),
              HasSubstr("--resume: config.json has vision_layers = 3 but this run 4"));
  EXPECT_THAT(ErrorOf([&] { CheckStudyResumable(nlohmann::json(), now, "config.json"); }),
              HasSubstr("= nothing but this run"));
}

TEST(VlmStudyTest, RefusesEqualSeedsAndNoSizes) {
  VlmStudyConfig c;
  const TempDir tmp;
  c.out = tmp / "never_written";
  c.heldout_seed = c.seed;
  EXPECT_THAT(ErrorOf([&] { RunVlmStudy(c, [](const std::string&) {}); }), HasSubstr("would repeat training renders"));
  c = VlmStudyConfig{};
  c.sizes.clear();
  EXPECT_THAT(ErrorOf([&] { RunVlmStudy(c, [](const std::string&) {}); }), HasSubstr("no training set sizes"));
  c.sizes = {0, 10};
  EXPECT_THAT(ErrorOf([&] { RunVlmStudy(c, [](const std::string&) {}); }), HasSubstr("size 0 is not positive"));
}

TEST(VlmStudyTest, PlotCommandDrawsFromTheCsv) {
  EXPECT_EQ(StudyPlotCommand("out/s"), "python3 scripts/plot_vlm_study.py out/s/study.csv out/s/study.png");
}

}  // namespace
}  // namespace lcagent::vlm
