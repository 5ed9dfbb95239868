// Fuzz target: a VLM training dataset (HDF5) through LoadVlmDataset (vlm/vlm_dataset.h), whole
// and with a sample limit, as `vlm-train` and `vlm-eval` read one. The reader takes a path, so
// the input becomes a scratch file in memory (/dev/shm) per run: the input's bytes when its first
// byte is even, else a valid dataset (written at start by VlmDatasetWriter) edited by the recipe
// in the rest of the input (hdf5_recipe.h). A dataset that loads must be one training can use:
// samples within the limit, labels 0/1, one row per image.
#include <cstdint>
#include <fstream>
#include <iterator>

#include <torch/torch.h>

#include "core/caption.h"
#include "fuzz_common.h"
#include "hdf5_recipe.h"
#include "vlm/vlm_dataset.h"

namespace {

std::vector<uint8_t> g_base;  // a valid dataset: 3 samples of 2 views of 4 x 4, 9 captions, states of 3

const lcagent::fuzz::Hdf5Names& Names() {
  static const lcagent::fuzz::Hdf5Names names{{"images", "labels", "states"},
                                              {"/", "images", "labels", "states"},
                                              {"captions", "format", "seed"}};
  return names;
}

}  // namespace

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  using namespace lcagent;
  torch::set_num_threads(1);
  const std::string path = fuzz::ScratchDir() + "/base.h5";
  {
    vlm::VlmDatasetWriter w(path, AllCaptionTexts(), 2, 4, 4, {{"seed", std::int64_t{3}}}, 3);
    std::vector<uint8_t> views(2 * 4 * 4 * 3, 90);
    const float state[3] = {0.1f, -0.2f, 0.3f};
    for (int n = 0; n < 3; ++n) {
      std::vector<uint8_t> labels(kNumCaptions, 0);
      labels[n] = 1;
      w.Append(views.data(), labels, state);
    }
    w.Close();
  }
  std::ifstream in(path, std::ios::binary);
  g_base.assign(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace lcagent;
  if (size == 0) return 0;
  std::string path;
  if (data[0] % 2 == 0) {
    path = fuzz::ScratchFile("vlm_data.h5", data + 1, size - 1);
  } else {
    path = fuzz::ScratchFile("vlm_data.h5", g_base.data(), g_base.size());
    FuzzedDataProvider recipe(data + 1, size - 1);
    fuzz::ApplyHdf5Recipe(path, recipe, Names());
  }
  for (int64_t limit : {int64_t{-1}, int64_t{1}}) {
    fuzz::Refusing([&] {
      const vlm::VlmDataset d = vlm::LoadVlmDataset(path, limit);
      fuzz::Check(d.size() > 0 && (limit < 0 || d.size() <= limit), "a loaded dataset has samples, within the limit");
      fuzz::Check(d.labels.size(0) == d.size() && d.labels.le(1).all().item<bool>(), "labels are 0/1, one row per image");
    });
  }
  return 0;
}
