// Initialising our dual encoder from OpenAI CLIP weights (safetensors, OpenAI state-dict names)
// when the architectures differ only where adaptation is standard practice:
//   - visual.positional_embedding: the patch rows are resized to our grid (bicubic, as when
//     fine-tuning CLIP at another resolution) and repeated for each camera view;
//   - positional_embedding (text): the first context_length rows are kept (causal attention: a
//     caption that fits never looks at later positions);
//   - F16/BF16 checkpoints are cast to the model's float32.
// Every other tensor must match name, shape and dtype class exactly (the checked loader's rules).
#pragma once

#include <string>

#include "nn/state_dict_loader.h"
#include "vlm/clip_model.h"

namespace lcagent::vlm {

// Loads OpenAI-style CLIP weights from `path` into `model`, adapting as above; throws
// lcagent::Error naming the file and the tensor on any other mismatch (e.g. a word-tokenizer
// model, whose vocabulary is not CLIP's 49408 BPE ids).
StateDictLoadReport InitFromClipWeights(ClipModel& model, const std::string& path);

// The adapted tensors only (for tests): file tensors reshaped to `model`'s shapes.
TensorMap AdaptClipWeights(const TensorMap& file, const ClipModel& model, const std::string& source);

}  // namespace lcagent::vlm
