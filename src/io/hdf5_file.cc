#include "io/hdf5_file.h"

#include <algorithm>
#include <filesystem>
#include <limits>
#include <string>
#include <type_traits>
#include <vector>

#include <hdf5.h>

#include "core/error.h"
#include "core/text.h"

namespace lcagent {
namespace {

static_assert(std::is_same_v<hid_t, std::int64_t>, "H5File stores hid_t as int64_t (HDF5 >= 1.10)");

constexpr std::size_t kTargetChunkBytes = 256 * 1024;

// Turns off HDF5's automatic error-stack printing for the lifetime of the guard and restores the
// previous handler after, so an application that wants HDF5's own printing keeps it elsewhere.
class QuietHdf5 {
 public:
  QuietHdf5() {
    H5Eget_auto2(H5E_DEFAULT, &old_func_, &old_data_);
    H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
  }
  ~QuietHdf5() { H5Eset_auto2(H5E_DEFAULT, old_func_, old_data_); }
  QuietHdf5(const QuietHdf5&) = delete;
  QuietHdf5& operator=(const QuietHdf5&) = delete;

 private:
  H5E_auto2_t old_func_ = nullptr;
  void* old_data_ = nullptr;
};

// Owns one HDF5 identifier and closes it with the matching H5?close.
class Hid {
 public:
  Hid() = default;
  Hid(hid_t id, herr_t (*close)(hid_t)) : id_(id), close_(close) {}
  ~Hid() { reset(); }
  Hid(Hid&& o) noexcept : id_(o.id_), close_(o.close_) { o.id_ = H5I_INVALID_HID; }
  Hid& operator=(Hid&& o) noexcept {
    if (this != &o) {
      reset();
      id_ = o.id_;
      close_ = o.close_;
      o.id_ = H5I_INVALID_HID;
    }
    return *this;
  }
  Hid(const Hid&) = delete;
  Hid& operator=(const Hid&) = delete;
  hid_t get() const { return id_; }
  bool valid() const { return id_ >= 0; }
  void reset() {
    if (id_ >= 0 && close_ != nullptr) close_(id_);
    id_ = H5I_INVALID_HID;
  }
  // Closes now and says whether that worked: closing a dataset writes the chunks its cache still
  // holds, so for a written dataset a failed close is a failed write (full disk).
  bool Close() {
    const herr_t status = id_ >= 0 && close_ != nullptr ? close_(id_) : 0;
    id_ = H5I_INVALID_HID;
    return status >= 0;
  }

 private:
  hid_t id_ = H5I_INVALID_HID;
  herr_t (*close_)(hid_t) = nullptr;
};

herr_t CollectMessage(unsigned n, const H5E_error2_t* err, void* data) {
  auto* out = static_cast<std::vector<std::string>*>(data);
  if (err->desc != nullptr && err->desc[0] != '\0') {
    std::string desc = err->desc;
    std::replace(desc.begin(), desc.end(), '\n', ' ');  // the write error's ctime() timestamp ends in one
    out->push_back(desc);
  }
  return 0;
}

// The two innermost messages of HDF5's current error stack ("truncated file: eof = ..."), then clears it.
std::string Hdf5Reason() {
  std::vector<std::string> messages;
  H5Ewalk2(H5E_DEFAULT, H5E_WALK_DOWNWARD, CollectMessage, &messages);
  H5Eclear2(H5E_DEFAULT);
  if (messages.empty()) return "no HDF5 error message";
  std::string out;
  const size_t begin = messages.size() >= 2 ? messages.size() - 2 : 0;
  for (size_t i = begin; i < messages.size(); ++i) out += (out.empty() ? "" : ": ") + messages[i];
  return out;
}

// Throws lcagent::Error with `what` and HDF5's reason.
[[noreturn]] void Fail(const std::string& what) { throw Error(what + " (HDF5: " + Hdf5Reason() + ")"); }

hid_t FileType(H5Type t) {
  switch (t) {
    case H5Type::kUInt8: return H5T_STD_U8LE;
    case H5Type::kFloat32: return H5T_IEEE_F32LE;
    case H5Type::kInt64: return H5T_STD_I64LE;
    case H5Type::kFloat64: return H5T_IEEE_F64LE;
  }
  return H5T_STD_U8LE;
}

hid_t MemoryType(H5Type t) {
  switch (t) {
    case H5Type::kUInt8: return H5T_NATIVE_UINT8;
    case H5Type::kFloat32: return H5T_NATIVE_FLOAT;
    case H5Type::kInt64: return H5T_NATIVE_INT64;
    case H5Type::kFloat64: return H5T_NATIVE_DOUBLE;
  }
  return H5T_NATIVE_UINT8;
}

size_t TypeSize(H5Type t) { return t == H5Type::kUInt8 ? 1 : t == H5Type::kFloat32 ? 4 : 8; }  // int64, float64: 8

// Whether every prefix of `name` ("a", "a/b", ...) exists, so H5Lexists is only asked about the last link.
bool LinkExists(hid_t file, const std::string& name) {
  if (name.empty() || name == "/") return true;
  size_t pos = 0;
  while (true) {
    pos = name.find('/', pos + 1);
    const std::string prefix = name.substr(0, pos);
    if (!prefix.empty() && prefix != "/") {
      const htri_t e = H5Lexists(file, prefix.c_str(), H5P_DEFAULT);
      if (e <= 0) {
        H5Eclear2(H5E_DEFAULT);
        return false;
      }
    }
    if (pos == std::string::npos) return true;
  }
}

herr_t CollectDataset(hid_t, const char* name, const H5O_info_t* info, void* data) {
  if (info->type == H5O_TYPE_DATASET) static_cast<std::vector<std::string>*>(data)->push_back(name);
  return 0;
}

herr_t CollectLink(hid_t, const char* name, const H5L_info_t*, void* data) {
  static_cast<std::vector<std::string>*>(data)->push_back(name);
  return 0;
}

herr_t CollectAttribute(hid_t, const char* name, const H5A_info_t*, void* data) {
  static_cast<std::vector<std::string>*>(data)->push_back(name);
  return 0;
}

// The H5Type of a file datatype, or false if it is none of ours.
bool TypeOfFileType(hid_t type, H5Type* out) {
  const H5T_class_t cls = H5Tget_class(type);
  const size_t size = H5Tget_size(type);
  if (cls == H5T_INTEGER) {
    const H5T_sign_t sign = H5Tget_sign(type);
    if (size == 1 && sign == H5T_SGN_NONE) {
      *out = H5Type::kUInt8;
      return true;
    }
    if (size == 8 && sign == H5T_SGN_2) {
      *out = H5Type::kInt64;
      return true;
    }
  } else if (cls == H5T_FLOAT && (size == 4 || size == 8)) {
    *out = size == 4 ? H5Type::kFloat32 : H5Type::kFloat64;
    return true;
  }
  return false;
}

std::string DescribeFileType(hid_t type) {
  const H5T_class_t cls = H5Tget_class(type);
  const std::string size = std::to_string(H5Tget_size(type)) + "-byte ";
  switch (cls) {
    case H5T_INTEGER: return size + (H5Tget_sign(type) == H5T_SGN_NONE ? "unsigned integer" : "signed integer");
    case H5T_FLOAT: return size + "float";
    case H5T_STRING: return "string";
    case H5T_COMPOUND: return "compound";
    default: return "HDF5 type class " + std::to_string(static_cast<int>(cls));
  }
}

std::string ParentDirectoryHint(const std::string& path) {
  const std::filesystem::path parent = std::filesystem::path(path).parent_path();
  std::error_code ec;
  if (!parent.empty() && !std::filesystem::is_directory(parent, ec)) {
    return ": directory '" + parent.string() + "' does not exist (create it first)";
  }
  return "";
}

}  // namespace

const char* H5TypeName(H5Type type) {
  switch (type) {
    case H5Type::kUInt8: return "uint8";
    case H5Type::kFloat32: return "float32";
    case H5Type::kInt64: return "int64";
    case H5Type::kFloat64: return "float64";
  }
  return "?";
}

void SkipHdf5ExitCleanup() { H5dont_atexit(); }

// ---- file lifetime ---------------------------------------------------------------------------

H5File H5File::Create(const std::string& path, const H5FileOptions& options) {
  QuietHdf5 quiet;
  Hid fapl(H5Pcreate(H5P_FILE_ACCESS), H5Pclose);
  H5Pset_fclose_degree(fapl.get(), H5F_CLOSE_STRONG);
  if (options.format_1_10 && H5Pset_libver_bounds(fapl.get(), H5F_LIBVER_V110, H5F_LIBVER_V110) < 0) {
    Fail("H5File '" + path + "': cannot select the HDF5 1.10 file format");
  }
  const hid_t id = H5Fcreate(path.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, fapl.get());
  if (id < 0) {
    const std::string hint = ParentDirectoryHint(path);
    if (!hint.empty()) {
      H5Eclear2(H5E_DEFAULT);
      throw Error("H5File '" + path + "': cannot create" + hint);
    }
    Fail("H5File '" + path + "': cannot create (check the directory is writable)");
  }
  return H5File(id, path, true);
}

H5File H5File::Open(const std::string& path) { return OpenExisting(path, false); }

H5File H5File::OpenReadWrite(const std::string& path) { return OpenExisting(path, true); }

H5File H5File::OpenExisting(const std::string& path, bool writable) {
  QuietHdf5 quiet;
  std::error_code ec;
  if (!std::filesystem::exists(path, ec)) throw Error("H5File '" + path + "': file does not exist");
  if (std::filesystem::is_directory(path, ec)) throw Error("H5File '" + path + "': is a directory, not an HDF5 file");
  const htri_t is_hdf5 = H5Fis_hdf5(path.c_str());
  if (is_hdf5 == 0) throw Error("H5File '" + path + "': not an HDF5 file (no HDF5 signature)");
  if (is_hdf5 < 0) Fail("H5File '" + path + "': cannot read the file");
  Hid fapl(H5Pcreate(H5P_FILE_ACCESS), H5Pclose);
  H5Pset_fclose_degree(fapl.get(), H5F_CLOSE_STRONG);
  const hid_t id = H5Fopen(path.c_str(), writable ? H5F_ACC_RDWR : H5F_ACC_RDONLY, fapl.get());
  if (id < 0) {
    Fail("H5File '" + path + "': cannot open " + (writable ? "for writing" : "read-only") +
         "; the file is truncated, corrupt or locked by a writer");
  }
  return H5File(id, path, writable);
}

H5File::~H5File() {
  if (id_ >= 0) {
    QuietHdf5 quiet;
    H5Fclose(id_);
    H5Eclear2(H5E_DEFAULT);
  }
}

H5File::H5File(H5File&& other) noexcept
    : id_(other.id_), path_(std::move(other.path_)), writable_(other.writable_) {
  other.id_ = -1;
}

H5File& H5File::operator=(H5File&& other) noexcept {
  if (this != &other) {
    if (id_ >= 0) {
      QuietHdf5 quiet;
      H5Fclose(id_);
      H5Eclear2(H5E_DEFAULT);
    }
    id_ = other.id_;
    path_ = std::move(other.path_);
    writable_ = other.writable_;
    other.id_ = -1;
  }
  return *this;
}

void H5File::Close() {
  if (id_ < 0) return;
  QuietHdf5 quiet;
  const hid_t id = id_;
  id_ = -1;
  if (H5Fclose(id) < 0) Fail("H5File '" + path_ + "': closing failed");
}

void H5File::Flush() {
  RequireWritable("Flush");
  QuietHdf5 quiet;
  if (H5Fflush(id_, H5F_SCOPE_GLOBAL) < 0) Fail("H5File '" + path_ + "': flush failed");
}

void H5File::RequireOpen() const {
  if (id_ < 0) throw Error("H5File '" + path_ + "': file is closed");
}

void H5File::RequireWritable(const std::string& what) const {
  RequireOpen();
  if (!writable_) {
    throw Error("H5File '" + path_ + "': " + what + " needs a writable file (opened read-only; use H5File::OpenReadWrite)");
  }
}

std::size_t H5File::Numel(const std::vector<std::int64_t>& shape) {
  std::size_t n = 1;
  for (const std::int64_t d : shape) {
    if (d < 0) throw Error("H5File: negative dimension in shape " + ShapeText(shape));
    if (d != 0 && n > std::numeric_limits<std::size_t>::max() / static_cast<std::size_t>(d)) {
      throw Error("H5File: shape " + ShapeText(shape) + " overflows");
    }
    n *= static_cast<std::size_t>(d);
  }
  return n;
}

// ---- datasets --------------------------------------------------------------------------------

namespace {

// Creates dataset `name` of shape `shape` (unlimited rows), chunked and compressed.
Hid CreateDataset(hid_t file, const std::string& where, const std::string& name, H5Type type,
                  const std::vector<std::int64_t>& shape, const H5DatasetOptions& options, bool clamp_chunk) {
  if (shape.empty()) throw Error(where + "dataset '" + name + "': rank must be >= 1 (store scalars as attributes)");
  std::vector<hsize_t> dims(shape.size()), maxdims(shape.size()), chunk(shape.size());
  std::size_t row_bytes = TypeSize(type);
  for (size_t i = 0; i < shape.size(); ++i) {
    if (shape[i] < 0 || (i > 0 && shape[i] == 0)) {
      throw Error(where + "dataset '" + name + "': shape " + ShapeText(shape) +
                  " is not storable (dimensions after the first must be >= 1)");
    }
    dims[i] = maxdims[i] = chunk[i] = static_cast<hsize_t>(shape[i]);
    if (i > 0) row_bytes *= static_cast<std::size_t>(shape[i]);
  }
  maxdims[0] = H5S_UNLIMITED;
  std::int64_t rows = options.chunk_rows > 0 ? options.chunk_rows
                                             : std::max<std::int64_t>(1, kTargetChunkBytes / row_bytes);
  if (clamp_chunk && options.chunk_rows <= 0) rows = std::min<std::int64_t>(rows, std::max<std::int64_t>(1, shape[0]));
  chunk[0] = static_cast<hsize_t>(rows);
  if (options.gzip_level < 0 || options.gzip_level > 9) {
    throw Error(where + "dataset '" + name + "': gzip_level must be 0..9, got " + std::to_string(options.gzip_level));
  }

  Hid space(H5Screate_simple(static_cast<int>(dims.size()), dims.data(), maxdims.data()), H5Sclose);
  Hid dcpl(H5Pcreate(H5P_DATASET_CREATE), H5Pclose);
  Hid lcpl(H5Pcreate(H5P_LINK_CREATE), H5Pclose);
  if (!space.valid() || !dcpl.valid() || !lcpl.valid()) Fail(where + "dataset '" + name + "': cannot set up");
  if (H5Pset_chunk(dcpl.get(), static_cast<int>(chunk.size()), chunk.data()) < 0) {
    Fail(where + "dataset '" + name + "': bad chunk shape");
  }
  if (options.gzip_level > 0) {
    if (H5Zfilter_avail(H5Z_FILTER_DEFLATE) <= 0) throw Error(where + "this HDF5 build has no gzip (deflate) filter");
    if (type != H5Type::kUInt8) H5Pset_shuffle(dcpl.get());  // byte-shuffling multi-byte values compresses better
    H5Pset_deflate(dcpl.get(), static_cast<unsigned>(options.gzip_level));
  }
  H5Pset_fletcher32(dcpl.get());  // per-chunk checksum: a damaged chunk fails the read instead of returning garbage
  H5Pset_create_intermediate_group(lcpl.get(), 1);
  Hid ds(H5Dcreate2(file, name.c_str(), FileType(type), space.get(), lcpl.get(), dcpl.get(), H5P_DEFAULT), H5Dclose);
  if (!ds.valid()) Fail(where + "cannot create dataset '" + name + "'");
  return ds;
}

}  // namespace

void H5File::WriteRaw(const std::string& name, H5Type type, const std::vector<std::int64_t>& shape, const void* data,
                      const H5DatasetOptions& options) {
  RequireWritable("writing dataset '" + name + "'");
  QuietHdf5 quiet;
  const std::string where = "H5File '" + path_ + "': ";
  const std::size_t n = Numel(shape);
  if (n > 0 && data == nullptr) throw Error(where + "dataset '" + name + "': null data for shape " + ShapeText(shape));
  if (LinkExists(id_, name) && H5Ldelete(id_, name.c_str(), H5P_DEFAULT) < 0) {
    Fail(where + "cannot replace existing '" + name + "'");
  }
  Hid ds = CreateDataset(id_, where, name, type, shape, options, /*clamp_chunk=*/true);
  if (n > 0 && H5Dwrite(ds.get(), MemoryType(type), H5S_ALL, H5S_ALL, H5P_DEFAULT, data) < 0) {
    Fail(where + "writing dataset '" + name + "' failed");
  }
  if (!ds.Close()) Fail(where + "writing dataset '" + name + "' failed (flushing its chunks)");
}

void H5File::AppendRaw(const std::string& name, H5Type type, const std::vector<std::int64_t>& row_shape,
                       const void* data, std::int64_t rows, const H5DatasetOptions& options) {
  RequireWritable("appending to dataset '" + name + "'");
  QuietHdf5 quiet;
  const std::string where = "H5File '" + path_ + "': ";
  if (rows < 0) throw Error(where + "dataset '" + name + "': cannot append " + std::to_string(rows) + " rows");
  std::vector<std::int64_t> shape = {0};
  shape.insert(shape.end(), row_shape.begin(), row_shape.end());
  Hid ds;
  if (!LinkExists(id_, name)) {
    ds = CreateDataset(id_, where, name, type, shape, options, /*clamp_chunk=*/false);
  } else {
    const H5DatasetInfo info = Info(name);
    const std::vector<std::int64_t> have_rows(info.shape.begin() + 1, info.shape.end());
    if (info.type != type || have_rows != row_shape) {
      throw Error(where + "cannot append " + H5TypeName(type) + " rows of shape " + ShapeText(row_shape) +
                  " to dataset '" + name + "' of " + H5TypeName(info.type) + " " + ShapeText(info.shape));
    }
    shape[0] = info.shape[0];
    ds = Hid(H5Dopen2(id_, name.c_str(), H5P_DEFAULT), H5Dclose);
    if (!ds.valid()) Fail(where + "cannot open dataset '" + name + "'");
  }
  if (rows == 0) return;
  if (data == nullptr) throw Error(where + "dataset '" + name + "': null data for " + std::to_string(rows) + " rows");
  const std::int64_t old_rows = shape[0];
  shape[0] = old_rows + rows;
  std::vector<hsize_t> dims(shape.begin(), shape.end());
  if (H5Dset_extent(ds.get(), dims.data()) < 0) Fail(where + "cannot extend dataset '" + name + "'");
  Hid file_space(H5Dget_space(ds.get()), H5Sclose);
  std::vector<hsize_t> start(dims.size(), 0), count(dims);
  start[0] = static_cast<hsize_t>(old_rows);
  count[0] = static_cast<hsize_t>(rows);
  Hid mem_space(H5Screate_simple(static_cast<int>(count.size()), count.data(), nullptr), H5Sclose);
  if (!file_space.valid() || !mem_space.valid() ||
      H5Sselect_hyperslab(file_space.get(), H5S_SELECT_SET, start.data(), nullptr, count.data(), nullptr) < 0 ||
      H5Dwrite(ds.get(), MemoryType(type), mem_space.get(), file_space.get(), H5P_DEFAULT, data) < 0) {
    Fail(where + "appending " + std::to_string(rows) + " rows to dataset '" + name + "' failed");
  }
  if (!ds.Close()) Fail(where + "appending " + std::to_string(rows) + " rows to dataset '" + name + "' failed (flushing its chunks)");
}

H5DatasetInfo H5File::Info(const std::string& name) const {
  RequireOpen();
  QuietHdf5 quiet;
  const std::string where = "H5File '" + path_ + "': ";
  if (!HasDataset(name)) {
    const std::vector<std::string> names = DatasetNames();
    std::string have;
    for (const std::string& n : names) have += (have.empty() ? "" : ", ") + n;
    throw Error(where + "no dataset '" + name + "' (datasets: " + (have.empty() ? "none" : have) + ")");
  }
  Hid ds(H5Dopen2(id_, name.c_str(), H5P_DEFAULT), H5Dclose);
  if (!ds.valid()) Fail(where + "cannot open dataset '" + name + "'");
  Hid type(H5Dget_type(ds.get()), H5Tclose);
  Hid space(H5Dget_space(ds.get()), H5Sclose);
  if (!type.valid() || !space.valid()) Fail(where + "cannot read dataset '" + name + "' metadata");
  H5DatasetInfo info;
  if (!TypeOfFileType(type.get(), &info.type)) {
    throw Error(where + "dataset '" + name + "' holds " + DescribeFileType(type.get()) +
                " elements; supported: uint8, float32, int64, float64");
  }
  const int rank = H5Sget_simple_extent_ndims(space.get());
  if (rank < 0) Fail(where + "cannot read the shape of dataset '" + name + "'");
  std::vector<hsize_t> dims(static_cast<size_t>(rank));
  H5Sget_simple_extent_dims(space.get(), dims.data(), nullptr);
  info.shape.assign(dims.begin(), dims.end());
  info.stored_bytes = H5Dget_storage_size(ds.get());
  // In double: a crafted shape's byte count may overflow 64 bits.
  double bytes = static_cast<double>(TypeSize(info.type));
  for (const hsize_t d : dims) bytes *= static_cast<double>(d);
  if (bytes > static_cast<double>(H5MaxDatasetBytes(info.stored_bytes))) {
    char need[32];
    std::snprintf(need, sizeof need, "%.0f", bytes);
    throw Error(where + "dataset '" + name + "' claims shape " + ShapeText(info.shape) + " (" + need +
                " bytes) but holds only " + std::to_string(info.stored_bytes) +
                " bytes in the file, more than any compression expands to: the file is damaged or crafted");
  }
  return info;
}

std::uint64_t H5MaxDatasetBytes(std::uint64_t stored_bytes) {
  constexpr std::uint64_t kDeflateCeiling = 1032, kSlack = std::uint64_t{1} << 20;
  if (stored_bytes > (std::numeric_limits<std::uint64_t>::max() - kSlack) / kDeflateCeiling) {
    return std::numeric_limits<std::uint64_t>::max();
  }
  return stored_bytes * kDeflateCeiling + kSlack;
}

bool H5File::HasDataset(const std::string& name) const {
  RequireOpen();
  QuietHdf5 quiet;
  if (name.empty() || !LinkExists(id_, name)) return false;
  H5O_info_t oinfo;
  if (H5Oget_info_by_name2(id_, name.c_str(), &oinfo, H5O_INFO_BASIC, H5P_DEFAULT) < 0) {
    H5Eclear2(H5E_DEFAULT);
    return false;
  }
  return oinfo.type == H5O_TYPE_DATASET;
}

std::vector<std::string> H5File::DatasetNames() const {
  RequireOpen();
  QuietHdf5 quiet;
  std::vector<std::string> names;
  if (H5Ovisit2(id_, H5_INDEX_NAME, H5_ITER_INC, CollectDataset, &names, H5O_INFO_BASIC) < 0) {
    Fail("H5File '" + path_ + "': cannot list datasets");
  }
  std::sort(names.begin(), names.end());
  return names;
}

// ---- groups ----------------------------------------------------------------------------------

void H5File::CreateGroup(const std::string& name) {
  RequireWritable("creating group '" + name + "'");
  QuietHdf5 quiet;
  if (HasGroup(name)) return;
  const std::string where = "H5File '" + path_ + "': ";
  if (LinkExists(id_, name)) throw Error(where + "cannot create group '" + name + "': a dataset has that name");
  Hid lcpl(H5Pcreate(H5P_LINK_CREATE), H5Pclose);
  H5Pset_create_intermediate_group(lcpl.get(), 1);
  Hid group(H5Gcreate2(id_, name.c_str(), lcpl.get(), H5P_DEFAULT, H5P_DEFAULT), H5Gclose);
  if (!group.valid()) Fail(where + "cannot create group '" + name + "'");
}

bool H5File::HasGroup(const std::string& name) const {
  RequireOpen();
  QuietHdf5 quiet;
  if (name.empty() || name == "/") return true;
  if (!LinkExists(id_, name)) return false;
  H5O_info_t oinfo;
  if (H5Oget_info_by_name2(id_, name.c_str(), &oinfo, H5O_INFO_BASIC, H5P_DEFAULT) < 0) {
    H5Eclear2(H5E_DEFAULT);
    return false;
  }
  return oinfo.type == H5O_TYPE_GROUP;
}

std::vector<std::string> H5File::GroupMembers(const std::string& name) const {
  RequireOpen();
  QuietHdf5 quiet;
  const std::string where = "H5File '" + path_ + "': ";
  if (!HasGroup(name)) throw Error(where + "no group '" + name + "'");
  Hid group(H5Gopen2(id_, name.empty() ? "/" : name.c_str(), H5P_DEFAULT), H5Gclose);
  if (!group.valid()) Fail(where + "cannot open group '" + name + "'");
  std::vector<std::string> names;
  hsize_t idx = 0;
  if (H5Literate(group.get(), H5_INDEX_NAME, H5_ITER_INC, &idx, CollectLink, &names) < 0) {
    Fail(where + "cannot list group '" + name + "'");
  }
  std::sort(names.begin(), names.end());
  return names;
}

void H5File::CheckRowRange(const std::string& name, const std::vector<std::int64_t>& shape, std::int64_t first,
                           std::int64_t count) const {
  if (shape.empty() || first < 0 || count < 0 || first > shape[0] || count > shape[0] - first) {
    throw Error("H5File '" + path_ + "': rows [" + std::to_string(first) + ", " + std::to_string(first + count) +
                ") out of range for dataset '" + name + "' of shape " + ShapeText(shape));
  }
}

void H5File::ReadRaw(const std::string& name, H5Type type, std::int64_t first, std::int64_t count, void* out,
                     std::size_t capacity) const {
  const H5DatasetInfo info = Info(name);  // names the dataset if missing
  QuietHdf5 quiet;
  const std::string where = "H5File '" + path_ + "': ";
  if (info.type != type) {
    throw Error(where + "dataset '" + name + "' holds " + H5TypeName(info.type) + ", read as " + H5TypeName(type));
  }
  std::vector<std::int64_t> sel_shape = info.shape;
  if (count >= 0) {
    CheckRowRange(name, info.shape, first, count);
    sel_shape[0] = count;
  }
  if (Numel(sel_shape) != capacity) {
    throw Error(where + "dataset '" + name + "' changed shape while reading (now " + ShapeText(info.shape) + ")");
  }
  if (capacity == 0) return;
  Hid ds(H5Dopen2(id_, name.c_str(), H5P_DEFAULT), H5Dclose);
  Hid file_space(H5Dget_space(ds.get()), H5Sclose);
  std::vector<hsize_t> start(sel_shape.size(), 0), dims(sel_shape.begin(), sel_shape.end());
  if (count >= 0) start[0] = static_cast<hsize_t>(first);
  Hid mem_space(H5Screate_simple(static_cast<int>(dims.size()), dims.data(), nullptr), H5Sclose);
  if (!ds.valid() || !file_space.valid() || !mem_space.valid() ||
      H5Sselect_hyperslab(file_space.get(), H5S_SELECT_SET, start.data(), nullptr, dims.data(), nullptr) < 0) {
    Fail(where + "cannot select rows of dataset '" + name + "'");
  }
  if (H5Dread(ds.get(), MemoryType(type), mem_space.get(), file_space.get(), H5P_DEFAULT, out) < 0) {
    Fail(where + "reading dataset '" + name + "' failed (the file may be corrupt)");
  }
}

// ---- attributes ------------------------------------------------------------------------------

namespace {

// Opens `object` ("/" or a dataset/group name) of `file`, naming it in the error when missing.
Hid OpenObject(hid_t file, const std::string& where, const std::string& object) {
  const std::string name = object.empty() ? "/" : object;
  if (!LinkExists(file, name)) throw Error(where + "no object '" + name + "' to hold attributes");
  Hid obj(H5Oopen(file, name.c_str(), H5P_DEFAULT), H5Oclose);
  if (!obj.valid()) Fail(where + "cannot open object '" + name + "'");
  return obj;
}

// Creates (replacing) attribute `key` on `obj` with file type `type` and dataspace `space`, writes `value` of `mem_type`.
void PutAttribute(hid_t obj, const std::string& what, const std::string& key, hid_t type, hid_t space,
                  hid_t mem_type, const void* value) {
  if (H5Aexists(obj, key.c_str()) > 0 && H5Adelete(obj, key.c_str()) < 0) Fail(what + ": cannot replace");
  Hid attr(H5Acreate2(obj, key.c_str(), type, space, H5P_DEFAULT, H5P_DEFAULT), H5Aclose);
  if (!attr.valid()) Fail(what + ": cannot create");
  if (H5Awrite(attr.get(), mem_type, value) < 0) Fail(what + ": cannot write");
}

std::string AttrWhat(const std::string& path, const std::string& object, const std::string& key) {
  return "H5File '" + path + "': attribute '" + key + "' of '" + (object.empty() ? "/" : object) + "'";
}

// Opens attribute `key` of `obj`, naming the existing ones when it is missing.
Hid OpenAttribute(hid_t obj, const std::string& what, const std::string& key) {
  if (H5Aexists(obj, key.c_str()) <= 0) {
    H5Eclear2(H5E_DEFAULT);
    std::vector<std::string> names;
    hsize_t idx = 0;
    H5Aiterate2(obj, H5_INDEX_NAME, H5_ITER_INC, &idx, CollectAttribute, &names);
    std::string have;
    for (const std::string& n : names) have += (have.empty() ? "" : ", ") + n;
    throw Error(what + " does not exist (attributes: " + (have.empty() ? "none" : have) + ")");
  }
  Hid attr(H5Aopen(obj, key.c_str(), H5P_DEFAULT), H5Aclose);
  if (!attr.valid()) Fail(what + ": cannot open");
  return attr;
}

// What every attribute reader starts with: HDF5's own error printing off, the object and the
// attribute open, their type and space, and the text that names the attribute in errors.
struct AttributeRead {
  AttributeRead(hid_t file, const std::string& path, const std::string& object, const std::string& key)
      : what(AttrWhat(path, object, key)),
        obj(OpenObject(file, "H5File '" + path + "': ", object)),
        attr(OpenAttribute(obj.get(), what, key)),
        type(H5Aget_type(attr.get()), H5Tclose),
        space(H5Aget_space(attr.get()), H5Sclose) {}
  // Throws unless the attribute holds one integer (of either sign).
  void RequireOneInteger() const {
    if (H5Tget_class(type.get()) != H5T_INTEGER) throw Error(what + " is " + DescribeFileType(type.get()) + ", not an integer");
    if (H5Sget_simple_extent_npoints(space.get()) != 1) throw Error(what + " is not a single value");
  }
  QuietHdf5 quiet;  // first: constructed before, destroyed after every HDF5 call below
  std::string what;
  Hid obj, attr, type, space;
};

}  // namespace

void H5File::SetStringAttribute(const std::string& object, const std::string& key, const std::string& value) {
  RequireWritable("setting attribute '" + key + "'");
  QuietHdf5 quiet;
  const std::string what = AttrWhat(path_, object, key);
  Hid obj = OpenObject(id_, "H5File '" + path_ + "': ", object);
  Hid type(H5Tcopy(H5T_C_S1), H5Tclose);
  H5Tset_size(type.get(), H5T_VARIABLE);  // variable-length UTF-8: h5py reads it as str
  H5Tset_cset(type.get(), H5T_CSET_UTF8);
  Hid space(H5Screate(H5S_SCALAR), H5Sclose);
  const char* text = value.c_str();
  PutAttribute(obj.get(), what, key, type.get(), space.get(), type.get(), &text);
}

void H5File::SetIntAttribute(const std::string& object, const std::string& key, std::int64_t value) {
  RequireWritable("setting attribute '" + key + "'");
  QuietHdf5 quiet;
  Hid obj = OpenObject(id_, "H5File '" + path_ + "': ", object);
  Hid space(H5Screate(H5S_SCALAR), H5Sclose);
  PutAttribute(obj.get(), AttrWhat(path_, object, key), key, H5T_STD_I64LE, space.get(), H5T_NATIVE_INT64, &value);
}

void H5File::SetUIntAttribute(const std::string& object, const std::string& key, std::uint64_t value) {
  RequireWritable("setting attribute '" + key + "'");
  QuietHdf5 quiet;
  Hid obj = OpenObject(id_, "H5File '" + path_ + "': ", object);
  Hid space(H5Screate(H5S_SCALAR), H5Sclose);
  PutAttribute(obj.get(), AttrWhat(path_, object, key), key, H5T_STD_U64LE, space.get(), H5T_NATIVE_UINT64, &value);
}

void H5File::SetDoubleAttribute(const std::string& object, const std::string& key, double value) {
  RequireWritable("setting attribute '" + key + "'");
  QuietHdf5 quiet;
  Hid obj = OpenObject(id_, "H5File '" + path_ + "': ", object);
  Hid space(H5Screate(H5S_SCALAR), H5Sclose);
  PutAttribute(obj.get(), AttrWhat(path_, object, key), key, H5T_IEEE_F64LE, space.get(), H5T_NATIVE_DOUBLE, &value);
}

void H5File::SetDoublesAttribute(const std::string& object, const std::string& key, const std::vector<double>& values) {
  RequireWritable("setting attribute '" + key + "'");
  QuietHdf5 quiet;
  Hid obj = OpenObject(id_, "H5File '" + path_ + "': ", object);
  const hsize_t n = values.size();
  Hid space(n == 0 ? H5Screate(H5S_NULL) : H5Screate_simple(1, &n, nullptr), H5Sclose);
  PutAttribute(obj.get(), AttrWhat(path_, object, key), key, H5T_IEEE_F64LE, space.get(), H5T_NATIVE_DOUBLE,
               values.data());
}

std::string H5File::GetStringAttribute(const std::string& object, const std::string& key) const {
  RequireOpen();
  const AttributeRead a(id_, path_, object, key);
  const std::string& what = a.what;
  const Hid &attr = a.attr, &type = a.type, &space = a.space;
  if (H5Tget_class(type.get()) != H5T_STRING) throw Error(what + " is " + DescribeFileType(type.get()) + ", not a string");
  if (H5Sget_simple_extent_npoints(space.get()) != 1) throw Error(what + " is not a single string");
  if (H5Tis_variable_str(type.get()) > 0) {
    char* text = nullptr;  // HDF5 allocates it from the stored string
    if (H5Aread(attr.get(), type.get(), &text) < 0) Fail(what + ": cannot read");
    std::string out = text != nullptr ? text : "";
    H5free_memory(text);
    return out;
  }
  // A fixed-length string's size is a header field: allocate it only when the file holds it.
  if (H5Tget_size(type.get()) > H5Aget_storage_size(attr.get())) {
    throw Error(what + " claims " + std::to_string(H5Tget_size(type.get())) + " bytes but the file holds " +
                std::to_string(H5Aget_storage_size(attr.get())) + ": the file is damaged or crafted");
  }
  std::string out(H5Tget_size(type.get()), '\0');
  if (H5Aread(attr.get(), type.get(), out.data()) < 0) Fail(what + ": cannot read");
  out.resize(out.find('\0') == std::string::npos ? out.size() : out.find('\0'));  // NULLTERM / NULLPAD
  return out;
}

std::int64_t H5File::GetIntAttribute(const std::string& object, const std::string& key) const {
  RequireOpen();
  const AttributeRead a(id_, path_, object, key);
  a.RequireOneInteger();
  const std::string& what = a.what;
  const Hid &attr = a.attr, &type = a.type;
  if (H5Tget_sign(type.get()) == H5T_SGN_NONE) {
    // HDF5's conversion would clip a value above int64's range silently; read it as it is stored.
    std::uint64_t value = 0;
    if (H5Aread(attr.get(), H5T_NATIVE_UINT64, &value) < 0) Fail(what + ": cannot read");
    if (value > static_cast<std::uint64_t>(std::numeric_limits<std::int64_t>::max())) {
      throw Error(what + " is " + std::to_string(value) + ", above int64's range (read it with GetUIntAttribute)");
    }
    return static_cast<std::int64_t>(value);
  }
  std::int64_t value = 0;
  if (H5Aread(attr.get(), H5T_NATIVE_INT64, &value) < 0) Fail(what + ": cannot read");
  return value;
}

std::uint64_t H5File::GetUIntAttribute(const std::string& object, const std::string& key) const {
  RequireOpen();
  const AttributeRead a(id_, path_, object, key);
  a.RequireOneInteger();
  const std::string& what = a.what;
  const Hid &attr = a.attr, &type = a.type;
  if (H5Tget_sign(type.get()) != H5T_SGN_NONE) {
    std::int64_t value = 0;
    if (H5Aread(attr.get(), H5T_NATIVE_INT64, &value) < 0) Fail(what + ": cannot read");
    if (value < 0) throw Error(what + " is " + std::to_string(value) + ", expected a non-negative integer");
    return static_cast<std::uint64_t>(value);
  }
  std::uint64_t value = 0;
  if (H5Aread(attr.get(), H5T_NATIVE_UINT64, &value) < 0) Fail(what + ": cannot read");
  return value;
}

std::vector<double> H5File::GetDoublesAttribute(const std::string& object, const std::string& key) const {
  RequireOpen();
  const AttributeRead a(id_, path_, object, key);
  const std::string& what = a.what;
  const Hid &attr = a.attr, &type = a.type, &space = a.space;
  const H5T_class_t cls = H5Tget_class(type.get());
  if (cls != H5T_INTEGER && cls != H5T_FLOAT) throw Error(what + " is " + DescribeFileType(type.get()) + ", not numeric");
  const hssize_t n = H5Sget_simple_extent_npoints(space.get());
  if (n < 0) Fail(what + ": cannot read its size");
  // The element count is a header field: allocate for it only when the file holds that many.
  const double claimed = static_cast<double>(n) * static_cast<double>(H5Tget_size(type.get()));
  if (claimed > static_cast<double>(H5Aget_storage_size(attr.get()))) {
    throw Error(what + " claims " + std::to_string(n) + " values but the file holds " +
                std::to_string(H5Aget_storage_size(attr.get())) + " bytes of them: the file is damaged or crafted");
  }
  std::vector<double> values(static_cast<size_t>(n));
  if (n > 0 && H5Aread(attr.get(), H5T_NATIVE_DOUBLE, values.data()) < 0) Fail(what + ": cannot read");
  return values;
}

double H5File::GetDoubleAttribute(const std::string& object, const std::string& key) const {
  const std::vector<double> values = GetDoublesAttribute(object, key);
  if (values.size() != 1) {
    throw Error(AttrWhat(path_, object, key) + " has " + std::to_string(values.size()) + " values, expected 1");
  }
  return values[0];
}

bool H5File::HasAttribute(const std::string& object, const std::string& key) const {
  RequireOpen();
  QuietHdf5 quiet;
  Hid obj = OpenObject(id_, "H5File '" + path_ + "': ", object);
  const htri_t e = H5Aexists(obj.get(), key.c_str());
  if (e < 0) Fail(AttrWhat(path_, object, key) + ": cannot check");
  return e > 0;
}

H5AttributeKind H5File::AttributeKind(const std::string& object, const std::string& key) const {
  RequireOpen();
  QuietHdf5 quiet;
  const std::string what = AttrWhat(path_, object, key);
  Hid obj = OpenObject(id_, "H5File '" + path_ + "': ", object);
  Hid attr = OpenAttribute(obj.get(), what, key);
  Hid type(H5Aget_type(attr.get()), H5Tclose);
  switch (H5Tget_class(type.get())) {
    case H5T_STRING: return H5AttributeKind::kString;
    case H5T_INTEGER:
      return H5Tget_sign(type.get()) == H5T_SGN_NONE ? H5AttributeKind::kUnsignedInteger : H5AttributeKind::kSignedInteger;
    case H5T_FLOAT: return H5AttributeKind::kFloat;
    default: return H5AttributeKind::kOther;
  }
}

std::vector<std::string> H5File::AttributeNames(const std::string& object) const {
  RequireOpen();
  QuietHdf5 quiet;
  Hid obj = OpenObject(id_, "H5File '" + path_ + "': ", object);
  std::vector<std::string> names;
  hsize_t idx = 0;
  if (H5Aiterate2(obj.get(), H5_INDEX_NAME, H5_ITER_INC, &idx, CollectAttribute, &names) < 0) {
    Fail("H5File '" + path_ + "': cannot list attributes of '" + object + "'");
  }
  std::sort(names.begin(), names.end());
  return names;
}

}  // namespace lcagent
