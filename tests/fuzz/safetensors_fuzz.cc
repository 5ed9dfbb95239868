// Fuzz target: a safetensors image (weights, checkpoints, the MPI policy message) through
// ParseSafetensors (io/safetensors.h). A parsed file must describe exactly its data section, and
// writing it again with SerializeSafetensors must give a file that parses to the same tensors.
#include <cstdint>
#include <cstring>
#include <vector>

#include "fuzz_common.h"
#include "io/safetensors.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace lcagent;
  return fuzz::Refusing([&] {
    const SafetensorsFile file = ParseSafetensors(data, size, "fuzz input");
    std::uint64_t covered = 0;
    std::vector<TensorToWrite> again;
    for (const SafetensorsTensor& t : file.tensors) {
      fuzz::Check(t.begin == covered, "tensors tile the data section in offset order");
      fuzz::Check(t.nbytes() == ShapeNumel(t.shape) * DtypeSize(t.dtype), "a tensor's bytes are its shape x dtype");
      covered = t.end;
      again.push_back({t.name, t.dtype, t.shape, file.Bytes(t), static_cast<size_t>(t.nbytes())});
    }
    fuzz::Check(covered == file.data.size(), "the tensors cover the whole data section");
    const SafetensorsFile back = fuzz::Must("what parsed is written and parsed again", [&] {
      const std::vector<uint8_t> bytes = SerializeSafetensors(again, file.metadata);
      return ParseSafetensors(bytes.data(), bytes.size(), "fuzz round trip");
    });
    fuzz::Check(back.tensors.size() == file.tensors.size() && back.metadata == file.metadata, "the round trip keeps every tensor");
    for (const SafetensorsTensor& t : file.tensors) {
      const SafetensorsTensor& b = back.At(t.name);
      fuzz::Check(b.dtype == t.dtype && b.shape == t.shape && b.nbytes() == t.nbytes() &&
                      (t.nbytes() == 0 || std::memcmp(back.Bytes(b), file.Bytes(t), t.nbytes()) == 0),
                  "the round trip keeps each tensor's dtype, shape and bytes");
    }
  });
}
