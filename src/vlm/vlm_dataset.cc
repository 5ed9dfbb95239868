#include "vlm/vlm_dataset.h"

#include <hdf5.h>

#include <torch/torch.h>

#include "core/error.h"
#include "core/text.h"

namespace lcagent::vlm {
namespace {

// Closes an HDF5 handle with the right function when it goes out of scope.
class H5Handle {
 public:
  H5Handle() = default;
  H5Handle(hid_t id, herr_t (*close)(hid_t)) : id_(id), close_(close) {}
  ~H5Handle() { Reset(); }
  H5Handle(H5Handle&& o) noexcept : id_(o.id_), close_(o.close_) { o.id_ = -1; }
  H5Handle& operator=(H5Handle&& o) noexcept {
    if (this != &o) {
      Reset();
      id_ = o.id_, close_ = o.close_;
      o.id_ = -1;
    }
    return *this;
  }
  hid_t get() const { return id_; }
  bool ok() const { return id_ >= 0; }
  void Reset() {
    if (id_ >= 0 && close_) close_(id_);
    id_ = -1;
  }

 private:
  hid_t id_ = -1;
  herr_t (*close_)(hid_t) = nullptr;
};

void Check(herr_t status, const std::string& what) {
  if (status < 0) throw Error(what);
}

void WriteStringAttribute(hid_t obj, const std::string& name, const std::string& value, const std::string& path) {
  H5Handle type(H5Tcopy(H5T_C_S1), H5Tclose);
  Check(H5Tset_size(type.get(), value.empty() ? 1 : value.size()), "VLM dataset '" + path + "': string type");
  H5Handle space(H5Screate(H5S_SCALAR), H5Sclose);
  H5Handle attr(H5Acreate2(obj, name.c_str(), type.get(), space.get(), H5P_DEFAULT, H5P_DEFAULT), H5Aclose);
  if (!attr.ok()) throw Error("VLM dataset '" + path + "': cannot create attribute '" + name + "'");
  const std::string v = value.empty() ? std::string(1, '\0') : value;
  Check(H5Awrite(attr.get(), type.get(), v.data()), "VLM dataset '" + path + "': cannot write attribute '" + name + "'");
}

// Reads a string attribute (fixed or variable length); nullopt-like "" with found=false if absent/not a string.
bool ReadStringAttribute(hid_t obj, const char* name, std::string& out) {
  if (H5Aexists(obj, name) <= 0) return false;
  H5Handle attr(H5Aopen(obj, name, H5P_DEFAULT), H5Aclose);
  H5Handle type(H5Aget_type(attr.get()), H5Tclose);
  if (H5Tget_class(type.get()) != H5T_STRING) return false;
  if (H5Tis_variable_str(type.get()) > 0) {
    H5Handle mem(H5Tcopy(H5T_C_S1), H5Tclose);
    H5Tset_size(mem.get(), H5T_VARIABLE);
    char* s = nullptr;
    if (H5Aread(attr.get(), mem.get(), &s) < 0) return false;
    out = s ? s : "";
    H5free_memory(s);
    return true;
  }
  const std::size_t n = H5Tget_size(type.get());
  std::string buf(n, '\0');
  if (H5Aread(attr.get(), type.get(), buf.data()) < 0) return false;
  out = buf.c_str();
  return true;
}

herr_t CollectAttribute(hid_t obj, const char* name, const H5A_info_t*, void* op) {
  std::string value;
  if (ReadStringAttribute(obj, name, value)) (*static_cast<std::map<std::string, std::string>*>(op))[name] = value;
  return 0;
}

// Reads the first `limit` rows (all when < 0) of the rank-`rank` dataset `name`, whose elements
// must be `type` (kUInt8 or kFloat32), into a tensor of that type.
torch::Tensor ReadRows(hid_t file, const char* name, int rank, torch::ScalarType type, int64_t limit,
                       const std::string& path) {
  const bool is_float = type == torch::kFloat32;
  H5Handle ds;
  H5E_BEGIN_TRY { ds = H5Handle(H5Dopen2(file, name, H5P_DEFAULT), H5Dclose); }
  H5E_END_TRY;
  if (!ds.ok()) throw Error("VLM dataset '" + path + "': no dataset '/" + name + "' (not written by lcagent vlm-data?)");
  H5Handle file_type(H5Dget_type(ds.get()), H5Tclose);
  if (H5Tget_class(file_type.get()) != (is_float ? H5T_FLOAT : H5T_INTEGER) ||
      H5Tget_size(file_type.get()) != (is_float ? 4u : 1u)) {
    throw Error("VLM dataset '" + path + "': '/" + name + "' must be " + (is_float ? "float32" : "uint8"));
  }
  H5Handle space(H5Dget_space(ds.get()), H5Sclose);
  if (H5Sget_simple_extent_ndims(space.get()) != rank) {
    throw Error("VLM dataset '" + path + "': '/" + name + "' must have rank " + std::to_string(rank));
  }
  std::vector<hsize_t> dims(static_cast<std::size_t>(rank));
  H5Sget_simple_extent_dims(space.get(), dims.data(), nullptr);
  if (limit >= 0 && static_cast<hsize_t>(limit) < dims[0]) dims[0] = static_cast<hsize_t>(limit);
  std::vector<int64_t> shape(dims.begin(), dims.end());
  torch::Tensor out = torch::empty(shape, type);
  if (dims[0] == 0) return out;
  std::vector<hsize_t> start(dims.size(), 0);
  Check(H5Sselect_hyperslab(space.get(), H5S_SELECT_SET, start.data(), nullptr, dims.data(), nullptr),
        "VLM dataset '" + path + "': selection failed");
  H5Handle mem(H5Screate_simple(rank, dims.data(), nullptr), H5Sclose);
  if (H5Dread(ds.get(), is_float ? H5T_NATIVE_FLOAT : H5T_NATIVE_UINT8, mem.get(), space.get(), H5P_DEFAULT,
              out.data_ptr()) < 0) {
    throw Error("VLM dataset '" + path + "': reading '/" + name + "' failed (file truncated or corrupt?)");
  }
  return out;
}

}  // namespace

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
  htri_t is_h5 = -1;
  H5E_BEGIN_TRY { is_h5 = H5Fis_hdf5(path.c_str()); }
  H5E_END_TRY;
  if (is_h5 <= 0) {
    throw Error("VLM dataset '" + path + "': " + (is_h5 < 0 ? "cannot open (missing or unreadable)" : "not an HDF5 file") +
                "; create one with `lcagent vlm-data`");
  }
  H5Handle file;
  H5E_BEGIN_TRY { file = H5Handle(H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT), H5Fclose); }
  H5E_END_TRY;
  if (!file.ok()) throw Error("VLM dataset '" + path + "': cannot open as HDF5 (truncated or corrupt?)");
  VlmDataset d;
  H5Handle root(H5Gopen2(file.get(), "/", H5P_DEFAULT), H5Gclose);
  hsize_t idx = 0;
  H5Aiterate2(root.get(), H5_INDEX_NAME, H5_ITER_NATIVE, &idx, CollectAttribute, &d.attributes);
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
  d.images = ReadRows(file.get(), "images", 5, torch::kUInt8, limit, path);
  d.labels = ReadRows(file.get(), "labels", 2, torch::kUInt8, limit, path);
  if (H5Lexists(file.get(), "states", H5P_DEFAULT) > 0) {  // optional: files from before the state loss lack it
    d.states = ReadRows(file.get(), "states", 2, torch::kFloat32, limit, path);
  }
  d.Validate(path);
  return d;
}

struct VlmDatasetWriter::Handles {
  H5Handle file, images, labels, states;
};

VlmDatasetWriter::VlmDatasetWriter(const std::string& path, const std::vector<std::string>& captions, int num_views,
                                   int height, int width, const std::map<std::string, std::string>& attributes,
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
  H5E_BEGIN_TRY { h_->file = H5Handle(H5Fcreate(path.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT), H5Fclose); }
  H5E_END_TRY;
  if (!h_->file.ok()) throw Error(pre + "cannot create (does the directory exist?)");
  auto make = [&](const char* name, std::vector<hsize_t> row, hid_t type) {
    std::vector<hsize_t> dims = {0}, maxdims = {H5S_UNLIMITED}, chunk = {1};
    for (hsize_t r : row) dims.push_back(r), maxdims.push_back(r), chunk.push_back(r);
    if (row.size() == 1) chunk[0] = 256;  // label rows are tiny: many per chunk
    H5Handle space(H5Screate_simple(static_cast<int>(dims.size()), dims.data(), maxdims.data()), H5Sclose);
    H5Handle plist(H5Pcreate(H5P_DATASET_CREATE), H5Pclose);
    Check(H5Pset_chunk(plist.get(), static_cast<int>(chunk.size()), chunk.data()), pre + "chunking");
    Check(H5Pset_shuffle(plist.get()), pre + "shuffle filter");
    Check(H5Pset_deflate(plist.get(), 4), pre + "deflate filter");
    H5Handle ds(H5Dcreate2(h_->file.get(), name, type, space.get(), H5P_DEFAULT, plist.get(), H5P_DEFAULT),
                H5Dclose);
    if (!ds.ok()) throw Error(pre + "cannot create dataset '/" + name + "'");
    return ds;
  };
  h_->images = make("images", {hsize_t(num_views), hsize_t(height), hsize_t(width), 3}, H5T_STD_U8LE);
  h_->labels = make("labels", {hsize_t(num_captions_)}, H5T_STD_U8LE);
  if (state_size_ > 0) h_->states = make("states", {hsize_t(state_size_)}, H5T_IEEE_F32LE);
  H5Handle root(H5Gopen2(h_->file.get(), "/", H5P_DEFAULT), H5Gclose);
  WriteStringAttribute(root.get(), "captions", Join(captions, "\n"), path);
  WriteStringAttribute(root.get(), "format", "lcagent-vlm-data", path);
  for (const auto& [k, v] : attributes)
    if (k != "captions" && k != "format") WriteStringAttribute(root.get(), k, v, path);
}

VlmDatasetWriter::~VlmDatasetWriter() {
  try {
    Close();
  } catch (...) {
  }
}

void VlmDatasetWriter::Append(const uint8_t* views, const std::vector<uint8_t>& labels, const float* state) {
  const std::string pre = "VLM dataset '" + path_ + "': ";
  if (!h_->file.ok()) throw Error(pre + "writer already closed");
  if (static_cast<int>(labels.size()) != num_captions_) {
    throw Error(pre + "sample has " + std::to_string(labels.size()) + " labels, expected " + std::to_string(num_captions_));
  }
  if ((state != nullptr) != (state_size_ > 0)) {
    throw Error(pre + (state ? "a state given but the file was created without states"
                             : "the file was created with " + std::to_string(state_size_) + " state floats per sample but none given"));
  }
  auto append = [&](H5Handle& ds, std::vector<hsize_t> row, const void* data, hid_t mem_type) {
    std::vector<hsize_t> dims = {hsize_t(count_ + 1)}, start = {hsize_t(count_)}, count = {1};
    for (hsize_t r : row) dims.push_back(r), start.push_back(0), count.push_back(r);
    Check(H5Dset_extent(ds.get(), dims.data()), pre + "cannot extend");
    H5Handle space(H5Dget_space(ds.get()), H5Sclose);
    Check(H5Sselect_hyperslab(space.get(), H5S_SELECT_SET, start.data(), nullptr, count.data(), nullptr), pre + "select");
    H5Handle mem(H5Screate_simple(static_cast<int>(count.size()), count.data(), nullptr), H5Sclose);
    Check(H5Dwrite(ds.get(), mem_type, mem.get(), space.get(), H5P_DEFAULT, data), pre + "write failed (disk full?)");
  };
  append(h_->images, {hsize_t(num_views_), hsize_t(height_), hsize_t(width_), 3}, views, H5T_NATIVE_UINT8);
  append(h_->labels, {hsize_t(num_captions_)}, labels.data(), H5T_NATIVE_UINT8);
  if (state) append(h_->states, {hsize_t(state_size_)}, state, H5T_NATIVE_FLOAT);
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
  if (!h_ || !h_->file.ok()) return;
  h_->images.Reset();
  h_->labels.Reset();
  h_->states.Reset();
  H5Fflush(h_->file.get(), H5F_SCOPE_GLOBAL);
  h_->file.Reset();
}

}  // namespace lcagent::vlm
