// Fuzz target: a weights file as the models load it: ParseSafetensors, the tensors
// (nn/tensor_file.h TensorsFromSafetensors) and the checked state-dict load into a small module
// (nn/state_dict_loader.h LoadStateDict: names, shapes, dtypes, finite values). A load that
// succeeds must leave every parameter finite.
#include <cstdint>

#include <torch/torch.h>

#include "fuzz_common.h"
#include "io/safetensors.h"
#include "nn/state_dict_loader.h"
#include "nn/tensor_file.h"

namespace {

// A module with the kinds of tensors the project's models hold: float weights, a 0-d scalar
// parameter (CLIP's logit_scale) and an integer buffer.
struct SmallNet : torch::nn::Module {
  SmallNet() {
    fc = register_module("fc", torch::nn::Linear(3, 2));
    scale = register_parameter("logit_scale", torch::zeros({}));
    ids = register_buffer("ids", torch::arange(4, torch::kInt64));
  }
  torch::nn::Linear fc{nullptr};
  torch::Tensor scale, ids;
};

}  // namespace

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  torch::set_num_threads(1);  // one process per core under -jobs; and no pool threads to leak
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace lcagent;
  return fuzz::Refusing([&] {
    const SafetensorsFile file = ParseSafetensors(data, size, "fuzz input");
    const TensorMap tensors = TensorsFromSafetensors(file);
    SmallNet net;
    StateDictLoadOptions options;
    options.convert_float = size % 2 == 1;  // both settings, chosen by the input
    LoadStateDict(net, tensors, "fuzz input", options);
    for (const auto& p : net.parameters()) fuzz::Check(torch::isfinite(p).all().item<bool>(), "loaded weights are finite");
  });
}
