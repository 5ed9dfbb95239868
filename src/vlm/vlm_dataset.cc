#include "vlm/vlm_dataset.h"

#include <filesystem>
#include <optional>

#include <torch/torch.h>

#include "core/error.h"
#include "core/text.h"
#include "io/hdf5_file.h"

namespace lcagent::vlm {
namespace {

// Rows per chunk: one sample's views per chunk (a training batch reads scattered samples), and
// many of the tiny label and state rows.
constexpr std::int64_t kImageChunkRows = 1;
constexpr std::int64_t kRowChunkRows = 256;
constexpr int kGzipLevel = 4;

// Reads the first `limit` rows (all when < 0) of the rank-`rank` dataset `name`, whose elements
// must be `type` (kUInt8 or kFloat32), into a tensor of that type.
torch::Tensor ReadRows(const H5File& file, const char* name, int rank, torch::ScalarType type, int64_t limit) {
  const std::string pre = "VLM dataset '" + file.path() + "': ";
  if (!file.HasDataset(name)) throw Error(pre + "no dataset '/" + name + "' (not written by lcagent vlm-data?)");
  const bool is_float = type == torch::kFloat32;
  const std::string must_be = pre + "'/" + name + "' must be " + (is_float ? "float32" : "uint8");
  H5DatasetInfo info;
  try {
    info = file.Info(name);
  } catch (const Error& e) {  // e.g. an element type H5File does not map (int16, float64, ...)
    throw Error(must_be + ": " + e.what());
  }
  if (info.type != (is_float ? H5Type::kFloat32 : H5Type::kUInt8)) throw Error(must_be + ", got " + H5TypeName(info.type));
  if (static_cast<int>(info.shape.size()) != rank) {
    throw Error(pre + "'/" + name + "' must have rank " + std::to_string(rank));
  }
  std::vector<int64_t> shape = info.shape;
  if (limit >= 0 && limit < shape[0]) shape[0] = limit;
  torch::Tensor out = torch::empty(shape, type);
  if (shape[0] == 0) return out;
  try {
    if (is_float) {
      file.ReadRowsInto(name, 0, shape[0], out.data_ptr<float>(), static_cast<std::size_t>(out.numel()));
    } else {
      file.ReadRowsInto(name, 0, shape[0], out.data_ptr<uint8_t>(), static_cast<std::size_t>(out.numel()));
    }
  } catch (const Error& e) {
    throw Error(pre + "reading '/" + name + "' failed (file truncated or corrupt?): " + e.what());
  }
  return out;
}

}  // namespace

std::string VlmAttributeText(const VlmAttribute& value) {
  if (const auto* text = std::get_if<std::string>(&value)) return *text;
  if (const auto* i = std::get_if<std::int64_t>(&value)) return std::to_string(*i);
  if (const auto* u = std::get_if<std::uint64_t>(&value)) return std::to_string(*u);
  return std::to_string(std::get<double>(value));
}

std::optional<std::string> ReadVlmAttributeText(const H5File& file, const std::string& key) {
  if (!file.HasAttribute("/", key)) return std::nullopt;
  switch (file.AttributeKind("/", key)) {
    case H5AttributeKind::kString: return file.GetStringAttribute("/", key);
    case H5AttributeKind::kSignedInteger: return VlmAttributeText(file.GetIntAttribute("/", key));
    case H5AttributeKind::kUnsignedInteger: return VlmAttributeText(file.GetUIntAttribute("/", key));
    case H5AttributeKind::kFloat: return VlmAttributeText(file.GetDoubleAttribute("/", key));
    case H5AttributeKind::kOther: break;
  }
  return std::nullopt;
}

void VlmDataset::Validate(const std::string& source) const {
  const std::string pre = "VLM dataset '" + source + "': ";
  if (!images.defined() || !labels.defined()) throw Error(pre + "images or labels missing");
  if (images.scalar_type() != torch::kUInt8 || images.dim() != 5 || images.size(4) != 3) {
    throw Error(pre + "images must be uint8 [N, V, H, W, 3], got " + c10::str(images.sizes()));
  }
  if (labels.scalar_type() != torch::kUInt8 || labels.dim() != 2) throw Error(pre + "labels must be uint8 [N, C]");
  if (labels.size(0) != images.size(0)) {
    throw Error(pre + std::to_string(images.size(0)) + " images but " + std::to_string(labels.size(0)) + " label rows");
  }
  if (static_cast<int64_t>(captions.size()) != labels.size(1)) {
    throw Error(pre + std::to_string(captions.size()) + " captions but " + std::to_string(labels.size(1)) +
                " label columns");
  }
  if (states.defined() && (states.scalar_type() != torch::kFloat32 || states.dim() != 2 ||
                           states.size(0) != images.size(0) || states.size(1) == 0)) {
    throw Error(pre + "states must be float32 [N, S] with one row per image, got " + c10::str(states.sizes()));
  }
  if (images.size(0) == 0) throw Error(pre + "no samples (empty dataset)");
  if (labels.gt(1).any().item<bool>()) throw Error(pre + "labels must be 0 or 1");
}

VlmDataset VlmDataset::Subset(const std::vector<int64_t>& indices) const {
  const torch::Tensor idx = torch::tensor(indices, torch::kInt64);
  VlmDataset d;
  d.images = images.index_select(0, idx);
  d.labels = labels.index_select(0, idx);
  if (states.defined()) d.states = states.index_select(0, idx);
  d.captions = captions;
  d.attributes = attributes;
  return d;
}

VlmDataset VlmDataset::First(int64_t n) const {
  VlmDataset d = *this;
  d.images = images.slice(0, 0, n);
  d.labels = labels.slice(0, 0, n);
  if (states.defined()) d.states = states.slice(0, 0, n);
  return d;
}

VlmDataset LoadVlmDataset(const std::string& path, int64_t limit) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec)) {
    throw Error("VLM dataset '" + path + "': cannot open (missing or unreadable); create one with `lcagent vlm-data`");
  }
  std::optional<H5File> opened;
  try {
    opened.emplace(H5File::Open(path));
  } catch (const Error& e) {
    throw Error("VLM dataset '" + path + "': " + e.what() + "; create one with `lcagent vlm-data`");
  }
  const H5File& file = *opened;
  VlmDataset d;
  for (const std::string& key : file.AttributeNames("/")) {
    try {
      if (std::optional<std::string> text = ReadVlmAttributeText(file, key)) d.attributes[key] = *text;
    } catch (const Error&) {  // an array attribute (not one this writer makes) is not part of the description
    }
  }
  auto it = d.attributes.find("captions");
  if (it == d.attributes.end()) throw Error("VLM dataset '" + path + "': missing root attribute 'captions'");
  std::string line;
  for (char ch : it->second + "\n") {
    if (ch == '\n') {
      if (!Trim(line).empty()) d.captions.push_back(line);
      line.clear();
    } else {
      line += ch;
    }
  }
  d.attributes.erase("captions");
  d.images = ReadRows(file, "images", 5, torch::kUInt8, limit);
  d.labels = ReadRows(file, "labels", 2, torch::kUInt8, limit);
  if (file.HasDataset("states")) {  // optional: files from before the state loss lack it
    d.states = ReadRows(file, "states", 2, torch::kFloat32, limit);
  }
  d.Validate(path);
  return d;
}

struct VlmDatasetWriter::Handles {
  std::optional<H5File> file;  // empty once closed
};

VlmDatasetWriter::VlmDatasetWriter(const std::string& path, const std::vector<std::string>& captions, int num_views,
                                   int height, int width, const std::map<std::string, VlmAttribute>& attributes,
                                   int state_size)
    : h_(std::make_unique<Handles>()),
      path_(path),
      num_views_(num_views),
      height_(height),
      width_(width),
      num_captions_(static_cast<int>(captions.size())),
      state_size_(state_size) {
  const std::string pre = "VLM dataset '" + path + "': ";
  if (captions.empty() || num_views <= 0 || height <= 0 || width <= 0 || state_size < 0) throw Error(pre + "empty layout");
  try {
    h_->file.emplace(H5File::Create(path));
  } catch (const Error& e) {
    throw Error(pre + "cannot create (does the directory exist?): " + e.what());
  }
  H5File& f = *h_->file;
  // Empty datasets now, so a file closed before its first sample still has the layout.
  f.AppendRows<uint8_t>("images", ImageRow(), nullptr, 0, {kGzipLevel, kImageChunkRows});
  f.AppendRows<uint8_t>("labels", {num_captions_}, nullptr, 0, {kGzipLevel, kRowChunkRows});
  if (state_size_ > 0) f.AppendRows<float>("states", {state_size_}, nullptr, 0, {kGzipLevel, kRowChunkRows});
  f.SetStringAttribute("/", "captions", Join(captions, "\n"));
  f.SetStringAttribute("/", "format", "lcagent-vlm-data");
  for (const auto& [k, v] : attributes) {
    if (k == "captions" || k == "format") continue;
    if (const auto* text = std::get_if<std::string>(&v)) f.SetStringAttribute("/", k, *text);
    if (const auto* i = std::get_if<std::int64_t>(&v)) f.SetIntAttribute("/", k, *i);
    if (const auto* u = std::get_if<std::uint64_t>(&v)) f.SetUIntAttribute("/", k, *u);
    if (const auto* x = std::get_if<double>(&v)) f.SetDoubleAttribute("/", k, *x);
  }
}

std::vector<std::int64_t> VlmDatasetWriter::ImageRow() const { return {num_views_, height_, width_, 3}; }

VlmDatasetWriter::~VlmDatasetWriter() {
  try {
    Close();
  } catch (...) {
  }
}

void VlmDatasetWriter::Append(const uint8_t* views, const std::vector<uint8_t>& labels, const float* state) {
  const std::string pre = "VLM dataset '" + path_ + "': ";
  if (!h_->file) throw Error(pre + "writer already closed");
  if (static_cast<int>(labels.size()) != num_captions_) {
    throw Error(pre + "sample has " + std::to_string(labels.size()) + " labels, expected " + std::to_string(num_captions_));
  }
  if ((state != nullptr) != (state_size_ > 0)) {
    throw Error(pre + (state ? "a state given but the file was created without states"
                             : "the file was created with " + std::to_string(state_size_) + " state floats per sample but none given"));
  }
  H5File& f = *h_->file;
  try {
    f.AppendRows<uint8_t>("images", ImageRow(), views, 1);
    f.AppendRows<uint8_t>("labels", {num_captions_}, labels.data(), 1);
    if (state) f.AppendRows<float>("states", {state_size_}, state, 1);
  } catch (const Error& e) {
    throw Error(pre + "write failed (disk full?): " + e.what());
  }
  ++count_;
}

void VlmDatasetWriter::Append(const torch::Tensor& images, const torch::Tensor& labels, const torch::Tensor& states) {
  const std::string pre = "VLM dataset '" + path_ + "': ";
  if (images.scalar_type() != torch::kUInt8 || images.dim() != 5 || images.size(1) != num_views_ ||
      images.size(2) != height_ || images.size(3) != width_ || images.size(4) != 3) {
    throw Error(pre + "images must be uint8 [B, " + std::to_string(num_views_) + ", " + std::to_string(height_) + ", " +
                std::to_string(width_) + ", 3], got " + c10::str(images.sizes()));
  }
  if (labels.scalar_type() != torch::kUInt8 || labels.dim() != 2 || labels.size(0) != images.size(0)) {
    throw Error(pre + "labels must be uint8 [B, C] with B matching the images");
  }
  if (states.defined() && (states.scalar_type() != torch::kFloat32 || states.dim() != 2 ||
                           states.size(0) != images.size(0) || states.size(1) != state_size_)) {
    throw Error(pre + "states must be float32 [B, " + std::to_string(state_size_) + "] with B matching the images");
  }
  const torch::Tensor im = images.contiguous(), lb = labels.contiguous();
  const torch::Tensor st = states.defined() ? states.contiguous() : states;
  const int64_t per = im[0].numel();
  for (int64_t i = 0; i < im.size(0); ++i) {
    const uint8_t* row = lb.data_ptr<uint8_t>() + i * lb.size(1);
    const float* state = st.defined() ? st.data_ptr<float>() + i * state_size_ : nullptr;
    Append(im.data_ptr<uint8_t>() + i * per, std::vector<uint8_t>(row, row + lb.size(1)), state);
  }
}

void VlmDatasetWriter::Close() {
  if (!h_ || !h_->file) return;
  H5File file = std::move(*h_->file);
  h_->file.reset();
  file.Close();  // reports a failed final write instead of dropping it
}

}  // namespace lcagent::vlm
