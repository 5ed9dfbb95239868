// The VLM's training data: observations (all camera views) with the truth of every caption.
//
// HDF5 layout (written by VlmDatasetWriter, e.g. by `lcagent vlm-data`):
//   /images   uint8 [N, V, H, W, 3]  RGB views as rendered, chunked one sample per chunk, deflate
//             (every dataset through io/hdf5_file.h: gzip and a Fletcher-32 checksum per chunk)
//   /labels   uint8 [N, C]           1 where caption c is true of sample n (the annotator's output)
//   /states   float32 [N, S]         optional: the simulator state each sample was rendered from
//                                    (env/world_state.h StateVector: object and tool positions, held
//                                    object), the targets of the trainer's auxiliary state loss
//   root attributes: "captions" (text: the C caption texts joined by '\n', column order),
//   "format" = "lcagent-vlm-data", plus free-form ones (seed, scene parameters, ...), numbers as
//   HDF5 numbers (h5py reads an int or a float); files written before that hold them as text,
//   which the readers accept too.
#pragma once

#include <cstdint>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <variant>
#include <vector>

#include <torch/types.h>

namespace lcagent {
class H5File;
}

namespace lcagent::vlm {

// A root attribute's value as written: text, or a number stored as an HDF5 integer (int64, or
// uint64 for seeds of any bit pattern) or double. (An int literal is ambiguous: say int64_t{5}.)
using VlmAttribute = std::variant<std::string, std::int64_t, std::uint64_t, double>;

// The text of a value as VlmDataset::attributes holds it: strings as they are, integers in
// decimal, doubles as std::to_string (6 decimals: what files before numeric attributes held).
std::string VlmAttributeText(const VlmAttribute& value);

// Root attribute `key` of `file` as text (VlmAttributeText of its value), whether the file holds it
// as a number or, as older files do, as text; nullopt when missing or of another kind.
std::optional<std::string> ReadVlmAttributeText(const H5File& file, const std::string& key);

// An in-memory dataset (what training and evaluation consume).
struct VlmDataset {
  torch::Tensor images;               // uint8 [N, V, H, W, 3]
  torch::Tensor labels;               // uint8 [N, C], 0/1
  torch::Tensor states;               // float32 [N, S], or undefined when the file has no /states
  std::vector<std::string> captions;  // C texts, in label-column order
  std::map<std::string, std::string> attributes;  // file attributes (seed, ...) as text (VlmAttributeText)

  // Number of samples.
  int64_t size() const { return images.defined() ? images.size(0) : 0; }
  // Whether every sample has a state row.
  bool has_states() const { return states.defined(); }
  // Throws lcagent::Error naming `source` when shapes, dtypes or captions disagree, or it is empty.
  void Validate(const std::string& source) const;
  // The samples at `indices` (copies).
  VlmDataset Subset(const std::vector<int64_t>& indices) const;
  // The first min(n, size()) samples, every per-sample field (views, not copies).
  VlmDataset First(int64_t n) const;
};

// Reads a dataset file; `limit` >= 0 reads only the first `limit` samples. Throws lcagent::Error
// naming the path and what is wrong (missing, not HDF5, missing datasets, empty, bad shapes).
VlmDataset LoadVlmDataset(const std::string& path, int64_t limit = -1);

// Appends samples to a new dataset file; the file is complete after Close() (or destruction).
// Debian's HDF5 is the serial (non-thread-safe) build: call a writer, and LoadVlmDataset, from one
// thread at a time (render in workers, write from the collecting thread).
class VlmDatasetWriter {
 public:
  // Creates `path` (truncating) for views of `num_views` x height x width RGB and these captions;
  // with `state_size` > 0 every sample also carries that many state floats (/states).
  VlmDatasetWriter(const std::string& path, const std::vector<std::string>& captions, int num_views, int height,
                   int width, const std::map<std::string, VlmAttribute>& attributes = {}, int state_size = 0);
  ~VlmDatasetWriter();
  VlmDatasetWriter(const VlmDatasetWriter&) = delete;
  VlmDatasetWriter& operator=(const VlmDatasetWriter&) = delete;

  // Appends one sample: `views` is V*H*W*3 bytes (view-major, row-major RGB), `labels` C values of
  // 0/1, `state` state_size floats (required exactly when the writer has states).
  void Append(const uint8_t* views, const std::vector<uint8_t>& labels, const float* state = nullptr);
  // Appends a batch: images uint8 [B, V, H, W, 3], labels uint8 [B, C], states float32 [B, S]
  // (undefined when the writer has none).
  void Append(const torch::Tensor& images, const torch::Tensor& labels, const torch::Tensor& states = {});
  // Samples written so far.
  int64_t size() const { return count_; }
  // Flushes and closes the file.
  void Close();

 private:
  struct Handles;
  // Shape of one sample's views: [V, H, W, 3].
  std::vector<int64_t> ImageRow() const;
  std::unique_ptr<Handles> h_;
  std::string path_;
  int64_t count_ = 0;
  int num_views_, height_, width_, num_captions_, state_size_;
};

}  // namespace lcagent::vlm
