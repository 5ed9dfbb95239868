// HDF5 files through the C API (libhdf5 1.10), RAII-wrapped: whole-array datasets, extendible
// row datasets (append N rows, flush, reopen, append more), and attributes.
//
// Every dataset is chunked, gzip-compressed and Fletcher-32 checksummed (a damaged chunk fails the
// read), with an unlimited first dimension ("rows"), so any dataset written in one call can later
// be appended to. Shapes are row-major (C order), as h5py
// and numpy see them. Names may contain '/' ("episodes/images"); missing groups are created.
//
//   H5File f = H5File::Create("vlm_data.h5");
//   f.Write<uint8_t>("images", {n, 2, 128, 128, 3}, images.data());
//   f.Write<uint8_t>("labels", {n, 9}, labels.data());
//   f.SetIntAttribute("/", "seed", 7);
//   H5Array<uint8_t> labels = H5File::Open("vlm_data.h5").Read<uint8_t>("labels");
//
// HDF5 prints its error stack to stderr by default; H5File turns that off around each of its
// calls and puts the innermost HDF5 messages into the lcagent::Error it throws instead.
// Not thread-safe: use one H5File per thread, or lock around it.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <utility>
#include <vector>

namespace lcagent {

// Element types a dataset can hold (stored little-endian).
enum class H5Type { kUInt8, kFloat32, kInt64, kFloat64 };

// "uint8", "float32", "int64", "float64" for messages.
const char* H5TypeName(H5Type type);

// What an attribute holds, as far as reading it goes (AttributeKind).
enum class H5AttributeKind { kString, kSignedInteger, kUnsignedInteger, kFloat, kOther };

// Maps a C++ element type to its H5Type; only uint8_t, float, int64_t and double are defined.
template <typename T>
struct H5TypeOf;
template <>
struct H5TypeOf<std::uint8_t> {
  static constexpr H5Type kType = H5Type::kUInt8;
};
template <>
struct H5TypeOf<float> {
  static constexpr H5Type kType = H5Type::kFloat32;
};
template <>
struct H5TypeOf<std::int64_t> {
  static constexpr H5Type kType = H5Type::kInt64;
};
template <>
struct H5TypeOf<double> {
  static constexpr H5Type kType = H5Type::kFloat64;
};

// A dataset read back: its shape and row-major elements.
template <typename T>
struct H5Array {
  std::vector<std::int64_t> shape;
  std::vector<T> data;
};

// Tells HDF5 not to close its open files from an atexit handler; for programs, called before any
// other HDF5 use. Why: after a write fails (a full disk), HDF5 1.10 keeps the file it could not
// close in its tables, and closing it again at exit crashes (SIGSEGV in H5F__close_cb) after the
// program has reported the error; every file lcagent writes is closed by its owner before exit.
void SkipHdf5ExitCleanup();

// How a dataset is stored.
struct H5DatasetOptions {
  int gzip_level = 4;            // 0 (off) .. 9; a middle setting: most of the size gain, far less time than 9
  std::int64_t chunk_rows = 0;   // rows per chunk; 0 = about 256 KiB per chunk (>= 1 row; Write caps it at its row count)
};

// How a file is created.
struct H5FileOptions {
  // The HDF5 1.10 file format (superblock 3, compact chunk indexes, v2 object headers): a third of
  // the bytes for many small datasets (measured on lifelong-store shards: 3.2 kB -> 1.1 kB per
  // step without images), readable by HDF5 >= 1.10 (h5py 3). Its superblock marks a file open for
  // writing, so a file whose writer died before Close does not open at all (`h5clear -s` clears
  // the mark): only for files written whole and closed before anyone reads them.
  bool format_1_10 = false;
};

// Shape and element type of a stored dataset.
struct H5DatasetInfo {
  H5Type type = H5Type::kUInt8;
  std::vector<std::int64_t> shape;
  std::uint64_t stored_bytes = 0;  // what its chunks take in the file (after compression)
};

// The most bytes a dataset of `stored_bytes` in the file can hold: deflate's ceiling (1032:1)
// plus 1 MiB for the smallest datasets. A shape that needs more is not backed by data (its chunks
// were never written, and HDF5 would read them as zeros): only a damaged or crafted file has one,
// and Info refuses it, so that no reader allocates what a header merely claims.
std::uint64_t H5MaxDatasetBytes(std::uint64_t stored_bytes);

// An open HDF5 file; closes it on destruction. Move-only.
class H5File {
 public:
  // Creates (truncating) `path` for reading and writing; throws lcagent::Error naming the path.
  static H5File Create(const std::string& path, const H5FileOptions& options = {});
  // Opens an existing file read-only; throws lcagent::Error naming the path when it is missing,
  // not an HDF5 file, or truncated/corrupt.
  static H5File Open(const std::string& path);
  // Opens an existing file for reading and appending; errors as Open.
  static H5File OpenReadWrite(const std::string& path);

  // Closes the file silently (use Close() to see errors).
  ~H5File();
  // Takes over the other file handle; the moved-from H5File is closed.
  H5File(H5File&& other) noexcept;
  // Closes this file, then takes over the other's handle.
  H5File& operator=(H5File&& other) noexcept;
  H5File(const H5File&) = delete;
  H5File& operator=(const H5File&) = delete;

  // Path the file was opened with.
  const std::string& path() const { return path_; }
  // Whether the file was opened for writing.
  bool writable() const { return writable_; }

  // Writes a whole array as dataset `name` (replacing an existing one of that name). `shape` has
  // rank >= 1, data holds product(shape) elements; shape[0] may be 0.
  template <typename T>
  void Write(const std::string& name, const std::vector<std::int64_t>& shape, const T* data,
             const H5DatasetOptions& options = {}) {
    WriteRaw(name, H5TypeOf<T>::kType, shape, data, options);
  }
  // Appends `rows` rows of shape `row_shape` to dataset `name`, creating it with shape [0, row_shape...]
  // if it is missing; throws if the existing dataset's type or row shape differs.
  template <typename T>
  void AppendRows(const std::string& name, const std::vector<std::int64_t>& row_shape, const T* data,
                  std::int64_t rows, const H5DatasetOptions& options = {}) {
    AppendRaw(name, H5TypeOf<T>::kType, row_shape, data, rows, options);
  }
  // Reads a whole dataset; throws if it is missing or its element type is not T.
  template <typename T>
  H5Array<T> Read(const std::string& name) const {
    H5Array<T> out;
    out.shape = Info(name).shape;
    out.data.resize(Numel(out.shape));
    ReadRaw(name, H5TypeOf<T>::kType, 0, -1, out.data.data(), out.data.size());
    return out;
  }
  // Reads rows [first, first + count) of a dataset (shape [count, row dims...]); throws if out of range.
  template <typename T>
  H5Array<T> ReadRows(const std::string& name, std::int64_t first, std::int64_t count) const {
    H5Array<T> out;
    out.shape = Info(name).shape;
    CheckRowRange(name, out.shape, first, count);
    out.shape[0] = count;
    out.data.resize(Numel(out.shape));
    ReadRaw(name, H5TypeOf<T>::kType, first, count, out.data.data(), out.data.size());
    return out;
  }

  // Reads rows [first, first + count) of a dataset into `out`, which holds `capacity` elements
  // (count x the row size); for callers that own the memory (a tensor). Throws as ReadRows.
  template <typename T>
  void ReadRowsInto(const std::string& name, std::int64_t first, std::int64_t count, T* out,
                    std::size_t capacity) const {
    ReadRaw(name, H5TypeOf<T>::kType, first, count, out, capacity);  // checks the type and the range
  }

  // Element type and shape of dataset `name`; throws naming the dataset (and the ones that exist) if
  // missing, or when its shape needs more bytes than its file storage can hold (H5MaxDatasetBytes).
  H5DatasetInfo Info(const std::string& name) const;
  // Whether dataset `name` exists.
  bool HasDataset(const std::string& name) const;
  // Full names of all datasets in the file ("images", "episodes/actions"), sorted.
  std::vector<std::string> DatasetNames() const;
  // Number of rows (first dimension) of dataset `name`.
  std::int64_t Rows(const std::string& name) const { return Info(name).shape.at(0); }

  // Groups ("data", "data/demo_0"): the containers datasets live in. Writing a dataset creates the
  // groups of its name; CreateGroup is for a group that must exist before (or without) any dataset,
  // e.g. to hold attributes. Creates missing parents; an existing group is left as it is.
  void CreateGroup(const std::string& name);
  // Whether group `name` exists ("/" always does).
  bool HasGroup(const std::string& name) const;
  // Names (not paths) of the links directly in group `name`, datasets and groups alike, sorted by
  // byte order ("demo_10" before "demo_2": callers that need a numeric order sort themselves).
  // Throws naming the group when it is missing.
  std::vector<std::string> GroupMembers(const std::string& name) const;

  // Attributes on an object: "/" for the file, or a dataset/group name. Setting replaces.
  // Sets a UTF-8 string attribute.
  void SetStringAttribute(const std::string& object, const std::string& key, const std::string& value);
  // Sets a 64-bit integer attribute.
  void SetIntAttribute(const std::string& object, const std::string& key, std::int64_t value);
  // Sets an unsigned 64-bit integer attribute (a seed: every bit pattern, read back by h5py as an
  // unsigned integer rather than a negative one).
  void SetUIntAttribute(const std::string& object, const std::string& key, std::uint64_t value);
  // Sets a double attribute.
  void SetDoubleAttribute(const std::string& object, const std::string& key, double value);
  // Sets a 1-D double array attribute (e.g. scene parameters).
  void SetDoublesAttribute(const std::string& object, const std::string& key, const std::vector<double>& values);
  // Reads a string attribute (fixed- or variable-length); throws naming object and key if missing or not a string.
  std::string GetStringAttribute(const std::string& object, const std::string& key) const;
  // Reads a scalar integer attribute; throws if missing, not an integer, or outside int64's range.
  std::int64_t GetIntAttribute(const std::string& object, const std::string& key) const;
  // Reads a scalar non-negative integer attribute (unsigned, or signed and >= 0); throws if missing,
  // not an integer, or negative.
  std::uint64_t GetUIntAttribute(const std::string& object, const std::string& key) const;
  // Reads a scalar numeric attribute (integer or float) as double; throws if missing or not numeric.
  double GetDoubleAttribute(const std::string& object, const std::string& key) const;
  // Reads a numeric attribute of any shape, flattened, as doubles.
  std::vector<double> GetDoublesAttribute(const std::string& object, const std::string& key) const;
  // Whether `object` has attribute `key`.
  bool HasAttribute(const std::string& object, const std::string& key) const;
  // What attribute `key` of `object` holds (a string, an integer, ...), so a reader can accept
  // more than one type (files from before a text attribute became an integer); throws if missing.
  H5AttributeKind AttributeKind(const std::string& object, const std::string& key) const;
  // Names of the attributes of `object`, sorted.
  std::vector<std::string> AttributeNames(const std::string& object) const;

  // Writes buffered data and metadata to disk: a process killed after Flush leaves a file that
  // opens with everything written so far. Caveat (HDF5 1.10 without SWMR): writes *after* a Flush
  // can rewrite a chunk in place before its index is updated, so dying between them may damage
  // flushed rows of that dataset too (seen here as a Fletcher-32 mismatch on read). For crash-safe
  // buffers, Close after each round or start a new file per round.
  void Flush();
  // Closes the file, reporting errors (the destructor closes silently); idempotent.
  void Close();

 private:
  H5File(std::int64_t id, std::string path, bool writable) : id_(id), path_(std::move(path)), writable_(writable) {}
  static H5File OpenExisting(const std::string& path, bool writable);
  void WriteRaw(const std::string& name, H5Type type, const std::vector<std::int64_t>& shape, const void* data,
                const H5DatasetOptions& options);
  void AppendRaw(const std::string& name, H5Type type, const std::vector<std::int64_t>& row_shape,
                 const void* data, std::int64_t rows, const H5DatasetOptions& options);
  // Reads rows [first, first + count) (count < 0: the whole dataset) into `out`, which holds `capacity` elements.
  void ReadRaw(const std::string& name, H5Type type, std::int64_t first, std::int64_t count, void* out,
               std::size_t capacity) const;
  void CheckRowRange(const std::string& name, const std::vector<std::int64_t>& shape, std::int64_t first,
                     std::int64_t count) const;
  static std::size_t Numel(const std::vector<std::int64_t>& shape);
  void RequireOpen() const;
  void RequireWritable(const std::string& what) const;

  std::int64_t id_ = -1;  // hid_t of the file (hid_t is int64_t in HDF5 >= 1.10); -1 when closed
  std::string path_;
  bool writable_ = false;
};

}  // namespace lcagent
