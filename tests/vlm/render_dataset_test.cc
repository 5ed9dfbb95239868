#include "vlm/render_dataset.h"

#include <filesystem>
#include <fstream>

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <torch/torch.h>

#include "core/caption.h"
#include "core/error.h"
#include "io/hdf5_file.h"
#include "temp_dir.h"
#include "vlm/vlm_dataset.h"

namespace lcagent::vlm {
namespace {

using ::testing::HasSubstr;
using lcagent::testing::TempDir;

// Writes `rows` blank samples with the attributes of `spec` (minus `drop`) to `path`, as vlm-data would.
// With `as_text`, every attribute is written as text, as files from before numeric attributes were.
std::string WriteLike(const std::string& path, const VlmDataSpec& spec, int64_t rows, const std::string& drop = "",
                      bool as_text = false) {
  std::vector<std::string> captions;
  for (const Caption& c : AllCaptions()) captions.push_back(CaptionText(c));
  std::map<std::string, VlmAttribute> attrs = VlmDataAttributes(spec);
  attrs.erase(drop);
  if (as_text) {
    for (auto& [key, value] : attrs) value = VlmAttributeText(value);
  }
  VlmDatasetWriter w(path, captions, 2, 8, 8, attrs);
  w.Append(torch::zeros({rows, 2, 8, 8, 3}, torch::kUInt8), torch::zeros({rows, kNumCaptions}, torch::kUInt8));
  w.Close();
  return path;
}

// Shares outside [0, 1], and holders without the variety they belong to, are refused with the
// value named, before anything is rendered or written.
TEST(RenderDatasetTest, SharesOutOfRangeAndHoldersWithoutVarietyAreRefusedBeforeRendering) {
  TempDir dir("render_dataset_shares");
  const std::string path = dir / "refused.h5";
  auto error = [&](const VlmDataSpec& spec) {
    try {
      RenderVlmDataset(path, spec);
    } catch (const Error& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  VlmDataSpec spec;
  spec.pairs = 4;
  spec.variety = true;
  spec.holders = 1.5;
  EXPECT_THAT(error(spec), HasSubstr("holder must be in [0, 1], got 1.5"));
  spec.holders = 0.5;
  spec.in_motion = -0.25;
  EXPECT_THAT(error(spec), HasSubstr("held-in-motion scenes must be in [0, 1], got -0.25"));
  spec.in_motion = 0;
  spec.variety = false;
  EXPECT_THAT(error(spec), HasSubstr("pass --variety with --holders"));
  EXPECT_FALSE(std::filesystem::exists(path));
}

TEST(RenderDatasetTest, MatchesOnlyTheSameSpec) {
  VlmDataSpec spec;
  spec.seed = 7;
  spec.pairs = 5;
  const TempDir tmp;
  const std::string path = WriteLike(tmp / "match.h5", spec, 5);
  std::string why;
  EXPECT_TRUE(VlmDatasetMatches(path, spec, &why)) << why;
  spec.threads = 4;  // not a property of the data
  EXPECT_TRUE(VlmDatasetMatches(path, spec, &why)) << why;
  VlmDataSpec other = spec;
  other.seed = 8;
  EXPECT_FALSE(VlmDatasetMatches(path, other, &why));
  EXPECT_EQ(why, "seed 7, wanted 8");
  other = spec;
  other.pairs = 6;
  EXPECT_FALSE(VlmDatasetMatches(path, other, &why));
  EXPECT_THAT(why, HasSubstr("pairs 5, wanted 6"));
  other = spec;
  other.kind = SceneKind::kRandomPolicy;
  EXPECT_FALSE(VlmDatasetMatches(path, other, &why));
  EXPECT_THAT(why, HasSubstr("kinds mix, wanted random_policy"));
  other = spec;
  other.env.workspace_half += 0.01;
  EXPECT_FALSE(VlmDatasetMatches(path, other, &why));
  EXPECT_THAT(why, HasSubstr("workspace_half"));
}

// Rendered files carry each sample's state vector, and it agrees with the annotator's labels: the
// held one-hot is exactly the "grasping" captions, and a stacked object stands higher than its support.
TEST(RenderDatasetTest, StatesAgreeWithTheLabels) {
  const TempDir tmp;
  const std::string path = tmp / "rendered.h5";
  VlmDataSpec spec;
  spec.seed = 5;
  spec.pairs = 24;
  spec.progress = false;
  RenderVlmDataset(path, spec);
  const VlmDataset d = LoadVlmDataset(path);
  ASSERT_TRUE(d.has_states());
  ASSERT_EQ(d.states.size(0), 24);
  ASSERT_EQ(d.states.size(1), 15);
  int stacked = 0;
  for (int64_t i = 0; i < d.size(); ++i) {
    for (std::size_t c = 0; c < AllCaptions().size(); ++c) {
      const Caption& cap = AllCaptions()[c];
      const bool truth = d.labels[i][static_cast<int64_t>(c)].item<int>() == 1;
      const int obj = ColorIndex(cap.object), sup = ColorIndex(cap.support);
      if (cap.kind == CaptionKind::kGrasping) {
        EXPECT_EQ(truth, d.states[i][12 + obj].item<float>() == 1.0f) << "sample " << i << ", " << CaptionText(cap);
      } else if (truth) {
        ++stacked;
        EXPECT_GT(d.states[i][3 * obj + 2].item<float>(), d.states[i][3 * sup + 2].item<float>() + 0.01f)
            << "sample " << i << ", " << CaptionText(cap);
      }
    }
  }
  EXPECT_GT(stacked, 0) << "the scene mix should include stacks";
}

// seed and pairs are HDF5 integers (h5py reads ints), the scene's sizes doubles; a file that holds
// them as text (written before) still matches its spec and loads with the same attribute texts.
TEST(RenderDatasetTest, NumericAttributesAreNumbersAndOldTextOnesStillMatch) {
  VlmDataSpec spec;
  spec.seed = 0xF00DFACEDEADBEEFull;  // a derived seed: above int64's range
  spec.pairs = 3;
  const TempDir tmp;
  const std::string typed = WriteLike(tmp / "typed.h5", spec, 3);
  {
    const H5File f = H5File::Open(typed);
    EXPECT_EQ(f.AttributeKind("/", "seed"), H5AttributeKind::kUnsignedInteger);
    EXPECT_EQ(f.GetUIntAttribute("/", "seed"), spec.seed);
    EXPECT_EQ(f.AttributeKind("/", "pairs"), H5AttributeKind::kSignedInteger);
    EXPECT_EQ(f.GetIntAttribute("/", "pairs"), 3);
    EXPECT_EQ(f.AttributeKind("/", "workspace_half"), H5AttributeKind::kFloat);
    EXPECT_DOUBLE_EQ(f.GetDoubleAttribute("/", "workspace_half"), spec.env.workspace_half);
    EXPECT_EQ(f.AttributeKind("/", "kinds"), H5AttributeKind::kString);
  }
  const std::string old = WriteLike(tmp / "text.h5", spec, 3, "", /*as_text=*/true);
  EXPECT_EQ(H5File::Open(old).AttributeKind("/", "seed"), H5AttributeKind::kString);
  std::string why;
  for (const std::string& path : {typed, old}) {
    EXPECT_TRUE(VlmDatasetMatches(path, spec, &why)) << path << ": " << why;
    VlmDataSpec other = spec;
    other.pairs = 4;
    EXPECT_FALSE(VlmDatasetMatches(path, other, &why));
    EXPECT_THAT(why, HasSubstr("pairs 3, wanted 4")) << path;
    const VlmDataset d = LoadVlmDataset(path);
    EXPECT_EQ(d.attributes.at("seed"), "17297757510206078703") << path;
    EXPECT_EQ(d.attributes.at("pairs"), "3") << path;
    EXPECT_EQ(d.attributes.at("workspace_half"), "0.170000") << path;
  }
}

TEST(RenderDatasetTest, IncompleteOldOrForeignFiles) {
  VlmDataSpec spec;
  spec.pairs = 4;
  std::string why;
  const TempDir tmp;
  // Fewer rows than the attributes promise (an interrupted render).
  const std::string short_file = WriteLike(tmp / "short.h5", spec, 3);
  EXPECT_FALSE(VlmDatasetMatches(short_file, spec, &why));
  EXPECT_THAT(why, HasSubstr("images has 3 rows, wanted 4"));
  // Files from before --kind have no "kinds" attribute: they are the mix.
  const std::string old_file = WriteLike(tmp / "old.h5", spec, 4, "kinds");
  EXPECT_TRUE(VlmDatasetMatches(old_file, spec, &why)) << why;
  EXPECT_FALSE(VlmDatasetMatches(old_file + ".missing", spec, &why));
  EXPECT_EQ(why, "missing");
  const std::string text = old_file + ".txt";
  std::ofstream(text) << "not hdf5";
  EXPECT_FALSE(VlmDatasetMatches(text, spec, &why));
  EXPECT_THAT(why, HasSubstr("unreadable"));
}

}  // namespace
}  // namespace lcagent::vlm
