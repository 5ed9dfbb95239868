#include "vlm/clip_init.h"

#include <cmath>

#include <torch/torch.h>

#include "core/error.h"

namespace lcagent::vlm {

TensorMap AdaptClipWeights(const TensorMap& file, const ClipModel& model, const std::string& source) {
  TensorMap out = file;
  const std::string pre = "initialising from '" + source + "': ";
  auto vis = out.find("visual.positional_embedding");
  if (vis != out.end()) {
    const torch::Tensor src = vis->second.to(torch::kFloat32);
    const torch::Tensor& dst = model->visual->positional_embedding;
    if (src.dim() != 2 || src.size(1) != dst.size(1)) {
      throw Error(pre + "tensor 'visual.positional_embedding' has shape " + c10::str(src.sizes()) +
                  " but the model's width is " + std::to_string(dst.size(1)));
    }
    const int64_t src_grid = std::llround(std::sqrt(double(src.size(0) - 1)));
    if (src_grid * src_grid != src.size(0) - 1) {
      throw Error(pre + "tensor 'visual.positional_embedding' has " + std::to_string(src.size(0)) +
                  " rows, not 1 + a square grid");
    }
    const int64_t grid = model->config.Grid(), views = model->config.num_views, w = src.size(1);
    torch::Tensor patches = src.slice(0, 1);
    if (src_grid != grid) {
      torch::Tensor g = patches.reshape({1, src_grid, src_grid, w}).permute({0, 3, 1, 2});
      g = torch::nn::functional::interpolate(
          g, torch::nn::functional::InterpolateFuncOptions().size(std::vector<int64_t>{grid, grid}).mode(torch::kBicubic).align_corners(false));
      patches = g.permute({0, 2, 3, 1}).reshape({grid * grid, w});
    }
    vis->second = torch::cat({src.slice(0, 0, 1), patches.repeat({views, 1})}, 0).to(vis->second.scalar_type());
  }
  auto txt = out.find("positional_embedding");
  if (txt != out.end() && txt->second.dim() == 2 && txt->second.size(0) > model->config.context_length) {
    txt->second = txt->second.slice(0, 0, model->config.context_length).contiguous();
  }
  return out;
}

StateDictLoadReport InitFromClipWeights(ClipModel& model, const std::string& path) {
  StateDictLoadOptions opts;
  opts.convert_float = true;
  return LoadStateDict(*model, AdaptClipWeights(LoadTensorFile(path), model, path), path, opts);
}

}  // namespace lcagent::vlm
