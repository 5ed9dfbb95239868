#include "io/safetensors.h"

#include <algorithm>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <limits>

#include <nlohmann/json.hpp>

#include "core/error.h"
#include "core/files.h"
#include "core/text.h"

namespace lcagent {
namespace {

// The safetensors reference implementation caps the header at 100 MB; so do we, so that a
// corrupt length cannot make us allocate gigabytes.
constexpr std::uint64_t kMaxHeaderBytes = 100'000'000;

struct DtypeRow {
  TensorDtype dtype;
  const char* name;
  std::size_t size;
};

constexpr DtypeRow kDtypes[] = {
    {TensorDtype::kF32, "F32", 4},  {TensorDtype::kF64, "F64", 8}, {TensorDtype::kF16, "F16", 2},
    {TensorDtype::kBF16, "BF16", 2}, {TensorDtype::kI64, "I64", 8}, {TensorDtype::kI32, "I32", 4},
    {TensorDtype::kI16, "I16", 2},  {TensorDtype::kI8, "I8", 1},   {TensorDtype::kU8, "U8", 1},
    {TensorDtype::kBool, "BOOL", 1},
};

const DtypeRow& Row(TensorDtype dtype) {
  for (const DtypeRow& r : kDtypes)
    if (r.dtype == dtype) return r;
  throw Error("safetensors: unknown TensorDtype value " + std::to_string(static_cast<int>(dtype)));
}

std::string Prefix(const std::string& source) { return "safetensors file '" + source + "': "; }

std::string TensorPrefix(const std::string& source, const std::string& name) {
  return Prefix(source) + "tensor '" + name + "': ";
}

// Reads a JSON value as a non-negative integer that fits in uint64.
std::uint64_t NonNegative(const nlohmann::json& v, const std::string& what) {
  if (v.is_number_unsigned()) return v.get<std::uint64_t>();
  if (v.is_number_integer() && v.get<std::int64_t>() >= 0) return static_cast<std::uint64_t>(v.get<std::int64_t>());
  throw Error(what + " must be a non-negative integer, got " + v.dump());
}

std::uint64_t CheckedMul(std::uint64_t a, std::uint64_t b, const std::string& what) {
  if (a != 0 && b > std::numeric_limits<std::uint64_t>::max() / a) throw Error(what + ": size overflows 64 bits");
  return a * b;
}

}  // namespace

std::size_t DtypeSize(TensorDtype dtype) { return Row(dtype).size; }

std::string_view DtypeName(TensorDtype dtype) { return Row(dtype).name; }

TensorDtype ParseDtype(std::string_view name, std::string_view context) {
  std::string supported;
  for (const DtypeRow& r : kDtypes) {
    if (name == r.name) return r.dtype;
    supported += supported.empty() ? "" : ", ";
    supported += r.name;
  }
  throw Error(std::string(context) + "unsupported dtype '" + std::string(name) + "' (supported: " + supported + ")");
}

std::uint64_t ShapeNumel(const std::vector<std::int64_t>& shape) {
  std::uint64_t n = 1;
  for (std::int64_t d : shape) {
    if (d < 0) throw Error("tensor shape " + ShapeText(shape) + " has a negative dimension");
    n = CheckedMul(n, static_cast<std::uint64_t>(d), "tensor shape " + ShapeText(shape));
  }
  return n;
}

const SafetensorsTensor* SafetensorsFile::Find(std::string_view name) const {
  for (const SafetensorsTensor& t : tensors)
    if (t.name == name) return &t;
  return nullptr;
}

const SafetensorsTensor& SafetensorsFile::At(std::string_view name) const {
  const SafetensorsTensor* t = Find(name);
  if (!t) {
    throw Error(Prefix(source) + "no tensor named '" + std::string(name) + "' (the file has " +
                std::to_string(tensors.size()) + " tensors); is it the right weights file?");
  }
  return *t;
}

SafetensorsFile ParseSafetensors(const std::uint8_t* bytes, std::size_t size, const std::string& source) {
  static_assert(sizeof(std::uint64_t) == 8, "64-bit lengths");
  const std::string pre = Prefix(source);
  if (size < 8) {
    throw Error(pre + "only " + std::to_string(size) +
                " bytes, too short for the 8-byte header length (truncated or not a safetensors file)");
  }
  std::uint64_t n = 0;
  for (int i = 7; i >= 0; --i) n = (n << 8) | bytes[i];  // little-endian
  if (n > kMaxHeaderBytes) {
    throw Error(pre + "header length " + std::to_string(n) + " exceeds the 100 MB limit (corrupt or not a safetensors file)");
  }
  if (n > size - 8) {
    throw Error(pre + "header length " + std::to_string(n) + " exceeds the " + std::to_string(size - 8) +
                " bytes after the length field (file truncated?)");
  }
  if (n < 2 || bytes[8] != '{') {
    throw Error(pre + "header does not start with a JSON object '{' (not a safetensors file)");
  }
  nlohmann::json header;
  try {
    header = nlohmann::json::parse(reinterpret_cast<const char*>(bytes + 8), reinterpret_cast<const char*>(bytes + 8 + n));
  } catch (const nlohmann::json::exception& e) {
    throw Error(pre + "header is not valid JSON: " + e.what());
  }
  if (!header.is_object()) throw Error(pre + "header JSON is not an object");

  SafetensorsFile file;
  file.source = source;
  const std::uint64_t data_size = size - 8 - n;
  for (auto it = header.begin(); it != header.end(); ++it) {
    const std::string& name = it.key();
    const nlohmann::json& v = it.value();
    if (name == "__metadata__") {
      if (!v.is_object()) throw Error(pre + "__metadata__ must be an object of strings, got " + v.dump());
      for (auto m = v.begin(); m != v.end(); ++m) {
        if (!m.value().is_string()) {
          throw Error(pre + "__metadata__ entry '" + m.key() + "' must be a string, got " + m.value().dump());
        }
        file.metadata[m.key()] = m.value().get<std::string>();
      }
      continue;
    }
    const std::string tp = TensorPrefix(source, name);
    // The writer refuses an empty name too: a file that parses must be one that can be written back.
    if (name.empty()) throw Error(pre + "a tensor has an empty name (corrupt header)");
    if (!v.is_object()) throw Error(tp + "header entry must be an object, got " + v.dump());
    for (auto f = v.begin(); f != v.end(); ++f) {
      if (f.key() != "dtype" && f.key() != "shape" && f.key() != "data_offsets") {
        throw Error(tp + "unexpected header field '" + f.key() + "' (expected dtype, shape, data_offsets)");
      }
    }
    if (!v.contains("dtype") || !v["dtype"].is_string()) throw Error(tp + "missing string field 'dtype'");
    if (!v.contains("shape") || !v["shape"].is_array()) throw Error(tp + "missing array field 'shape'");
    if (!v.contains("data_offsets") || !v["data_offsets"].is_array() || v["data_offsets"].size() != 2) {
      throw Error(tp + "missing field 'data_offsets' [begin, end]");
    }
    SafetensorsTensor t;
    t.name = name;
    t.dtype = ParseDtype(v["dtype"].get<std::string>(), tp);
    std::uint64_t numel = 1;
    for (const nlohmann::json& d : v["shape"]) {
      const std::uint64_t dim = NonNegative(d, tp + "shape entry");
      if (dim > static_cast<std::uint64_t>(std::numeric_limits<std::int64_t>::max())) throw Error(tp + "dimension too large");
      t.shape.push_back(static_cast<std::int64_t>(dim));
      numel = CheckedMul(numel, dim, tp + "shape " + v["shape"].dump());
    }
    t.begin = NonNegative(v["data_offsets"][0], tp + "data_offsets[0]");
    t.end = NonNegative(v["data_offsets"][1], tp + "data_offsets[1]");
    if (t.end < t.begin) {
      throw Error(tp + "data_offsets [" + std::to_string(t.begin) + ", " + std::to_string(t.end) + "] end before begin");
    }
    const std::uint64_t expect = CheckedMul(numel, DtypeSize(t.dtype), tp + "shape " + ShapeText(t.shape));
    if (t.nbytes() != expect) {
      throw Error(tp + "shape " + ShapeText(t.shape) + " x " + std::string(DtypeName(t.dtype)) + " needs " +
                  std::to_string(expect) + " bytes but data_offsets [" + std::to_string(t.begin) + ", " +
                  std::to_string(t.end) + "] span " + std::to_string(t.nbytes()));
    }
    if (t.end > data_size) {
      throw Error(tp + "data_offsets [" + std::to_string(t.begin) + ", " + std::to_string(t.end) +
                  "] run past the end of the data section (" + std::to_string(data_size) + " bytes; file truncated?)");
    }
    file.tensors.push_back(std::move(t));
  }
  std::stable_sort(file.tensors.begin(), file.tensors.end(), [](const SafetensorsTensor& a, const SafetensorsTensor& b) {
    return a.begin != b.begin ? a.begin < b.begin : a.end < b.end;
  });
  // Like the reference implementation: tensors tile the data section exactly (no overlap, no gap).
  std::uint64_t pos = 0;
  const SafetensorsTensor* prev = nullptr;
  for (const SafetensorsTensor& t : file.tensors) {
    if (t.begin < pos) {
      throw Error(TensorPrefix(source, t.name) + "bytes [" + std::to_string(t.begin) + ", " + std::to_string(t.end) +
                  ") overlap tensor '" + prev->name + "' [" + std::to_string(prev->begin) + ", " +
                  std::to_string(prev->end) + ")");
    }
    if (t.begin > pos) {
      throw Error(TensorPrefix(source, t.name) + "starts at byte " + std::to_string(t.begin) +
                  " leaving a gap after byte " + std::to_string(pos) + " of the data section");
    }
    pos = t.end;
    prev = &t;
  }
  if (pos != data_size) {
    throw Error(pre + "data section has " + std::to_string(data_size) + " bytes but the tensors cover only " +
                std::to_string(pos) + " (trailing bytes: corrupt file)");
  }
  file.data.assign(bytes + 8 + n, bytes + size);
  return file;
}

SafetensorsFile ReadSafetensors(const std::string& path) {
  std::ifstream in(path, std::ios::binary | std::ios::ate);
  if (!in) throw Error(Prefix(path) + "cannot open for reading (missing file or no permission)");
  const std::streamoff size = in.tellg();
  if (size < 0) throw Error(Prefix(path) + "cannot determine the file size");
  std::vector<std::uint8_t> bytes(static_cast<std::size_t>(size));
  in.seekg(0);
  if (size > 0 && !in.read(reinterpret_cast<char*>(bytes.data()), size)) throw Error(Prefix(path) + "read failed");
  return ParseSafetensors(bytes.data(), bytes.size(), path);
}

std::vector<std::uint8_t> SerializeSafetensors(const std::vector<TensorToWrite>& tensors,
                                               const std::map<std::string, std::string>& metadata) {
  nlohmann::ordered_json header = nlohmann::ordered_json::object();
  if (!metadata.empty()) {
    nlohmann::ordered_json m = nlohmann::ordered_json::object();
    for (const auto& [k, v] : metadata) m[k] = v;
    header["__metadata__"] = m;
  }
  std::uint64_t offset = 0;
  for (const TensorToWrite& t : tensors) {
    const std::string tp = "safetensors write: tensor '" + t.name + "': ";
    if (t.name.empty()) throw Error("safetensors write: a tensor has an empty name");
    if (t.name == "__metadata__") throw Error(tp + "the name is reserved for metadata");
    if (header.contains(t.name)) throw Error(tp + "duplicate name");
    const std::uint64_t expect = CheckedMul(ShapeNumel(t.shape), DtypeSize(t.dtype), tp + "shape");
    if (t.nbytes != expect) {
      throw Error(tp + "shape " + ShapeText(t.shape) + " x " + std::string(DtypeName(t.dtype)) + " needs " +
                  std::to_string(expect) + " bytes, got " + std::to_string(t.nbytes));
    }
    if (t.nbytes > 0 && !t.data) throw Error(tp + "null data pointer");
    header[t.name] = {{"dtype", std::string(DtypeName(t.dtype))},
                      {"shape", t.shape},
                      {"data_offsets", {offset, offset + t.nbytes}}};
    offset += t.nbytes;
  }
  std::string json = header.dump();
  while ((8 + json.size()) % 8 != 0) json.push_back(' ');
  std::vector<std::uint8_t> out(8 + json.size() + offset);
  const std::uint64_t n = json.size();
  for (int i = 0; i < 8; ++i) out[i] = static_cast<std::uint8_t>(n >> (8 * i));
  std::memcpy(out.data() + 8, json.data(), json.size());
  std::uint8_t* p = out.data() + 8 + json.size();
  for (const TensorToWrite& t : tensors) {
    if (t.nbytes) std::memcpy(p, t.data, t.nbytes);
    p += t.nbytes;
  }
  return out;
}

void WriteSafetensors(const std::string& path, const std::vector<TensorToWrite>& tensors,
                      const std::map<std::string, std::string>& metadata) {
  const std::vector<std::uint8_t> bytes = SerializeSafetensors(tensors, metadata);
  try {
    // WriteBytesFile also checks the final flush and close.
    ReplaceFile(path, [&](const std::string& tmp) { WriteBytesFile(tmp, bytes.data(), bytes.size()); });
  } catch (const Error& e) {
    throw Error(Prefix(path) + e.what());
  }
}

}  // namespace lcagent
