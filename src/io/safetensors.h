// Safetensors files (torch-free): a validating reader and a writer.
//
// Format: 8-byte little-endian header length N, N bytes of UTF-8 JSON
//   {"<name>": {"dtype": "F32", "shape": [2, 3], "data_offsets": [begin, end]}, ...,
//    "__metadata__": {"<key>": "<string value>", ...}}
// then the raw little-endian, C-contiguous tensor bytes; offsets are relative to the start of the
// data section. The reader checks everything a corrupt or mismatched file can get wrong (header
// length vs file size, JSON shape, dtype names, shape x dtype size == byte range, ranges inside
// the data, no overlaps, no gaps, no trailing bytes) and names the file and the tensor in its error.
#pragma once

#include <cstddef>
#include <cstdint>
#include <map>
#include <string>
#include <string_view>
#include <vector>

namespace lcagent {

// Element type of a stored tensor (the safetensors dtype names in comments).
enum class TensorDtype { kF32, kF64, kF16, kBF16, kI64, kI32, kI16, kI8, kU8, kBool };

// Bytes per element: F64/I64 8, F32/I32 4, F16/BF16/I16 2, I8/U8/BOOL 1.
std::size_t DtypeSize(TensorDtype dtype);

// The safetensors spelling: "F32", "BF16", "BOOL", ...
std::string_view DtypeName(TensorDtype dtype);

// Parses a safetensors dtype name; throws lcagent::Error naming `context`, the name and the supported ones.
TensorDtype ParseDtype(std::string_view name, std::string_view context);

// Number of elements of a shape (1 for the 0-d shape []); throws on overflow.
std::uint64_t ShapeNumel(const std::vector<std::int64_t>& shape);

// One tensor of a parsed file: its header entry and where its bytes lie.
struct SafetensorsTensor {
  std::string name;
  TensorDtype dtype = TensorDtype::kF32;
  std::vector<std::int64_t> shape;  // empty for a 0-d (scalar) tensor
  std::uint64_t begin = 0;          // byte offset relative to the data section
  std::uint64_t end = 0;            // one past the last byte
  std::uint64_t nbytes() const { return end - begin; }
};

// A parsed safetensors file held in memory.
struct SafetensorsFile {
  std::string source;                          // path (or a label for in-memory buffers), for errors
  std::map<std::string, std::string> metadata;  // "__metadata__" entries
  std::vector<SafetensorsTensor> tensors;       // in data-offset order
  std::vector<std::uint8_t> data;               // the data section

  // The tensor called `name`, or nullptr.
  const SafetensorsTensor* Find(std::string_view name) const;
  // The tensor called `name`; throws lcagent::Error naming the file and the tensor when absent.
  const SafetensorsTensor& At(std::string_view name) const;
  // Pointer to a tensor's first byte (inside `data`).
  const std::uint8_t* Bytes(const SafetensorsTensor& t) const { return data.data() + t.begin; }
};

// Reads and validates a safetensors file; throws lcagent::Error naming the path and the culprit.
SafetensorsFile ReadSafetensors(const std::string& path);

// Parses and validates an in-memory safetensors image; `source` labels it in errors.
SafetensorsFile ParseSafetensors(const std::uint8_t* bytes, std::size_t size, const std::string& source);

// A tensor to write: the caller keeps `data` alive until the write returns.
struct TensorToWrite {
  std::string name;
  TensorDtype dtype = TensorDtype::kF32;
  std::vector<std::int64_t> shape;
  const void* data = nullptr;  // C-contiguous, little-endian, ShapeNumel(shape) * DtypeSize(dtype) bytes
  std::size_t nbytes = 0;      // must equal ShapeNumel(shape) * DtypeSize(dtype)
};

// Serialises tensors (laid out contiguously in the given order) and metadata into a safetensors
// image; the header is padded with spaces so the data starts 8-byte aligned. Throws on a size
// mismatch, an empty, duplicate or reserved ("__metadata__") name.
std::vector<std::uint8_t> SerializeSafetensors(const std::vector<TensorToWrite>& tensors,
                                               const std::map<std::string, std::string>& metadata = {});

// Writes SerializeSafetensors(...) to `path` (via a temporary file renamed into place).
void WriteSafetensors(const std::string& path, const std::vector<TensorToWrite>& tensors,
                      const std::map<std::string, std::string>& metadata = {});

}  // namespace lcagent
