#include "nn/tensor_file.h"

#include <cstring>

#include "core/error.h"

namespace lcagent {

torch::ScalarType ToTorchDtype(TensorDtype dtype) {
  switch (dtype) {
    case TensorDtype::kF32: return torch::kFloat32;
    case TensorDtype::kF64: return torch::kFloat64;
    case TensorDtype::kF16: return torch::kFloat16;
    case TensorDtype::kBF16: return torch::kBFloat16;
    case TensorDtype::kI64: return torch::kInt64;
    case TensorDtype::kI32: return torch::kInt32;
    case TensorDtype::kI16: return torch::kInt16;
    case TensorDtype::kI8: return torch::kInt8;
    case TensorDtype::kU8: return torch::kUInt8;
    case TensorDtype::kBool: return torch::kBool;
  }
  throw Error("ToTorchDtype: unknown dtype");
}

TensorDtype FromTorchDtype(torch::ScalarType type, const std::string& context) {
  switch (type) {
    case torch::kFloat32: return TensorDtype::kF32;
    case torch::kFloat64: return TensorDtype::kF64;
    case torch::kFloat16: return TensorDtype::kF16;
    case torch::kBFloat16: return TensorDtype::kBF16;
    case torch::kInt64: return TensorDtype::kI64;
    case torch::kInt32: return TensorDtype::kI32;
    case torch::kInt16: return TensorDtype::kI16;
    case torch::kInt8: return TensorDtype::kI8;
    case torch::kUInt8: return TensorDtype::kU8;
    case torch::kBool: return TensorDtype::kBool;
    default: break;
  }
  throw Error(context + "torch dtype " + std::string(c10::toString(type)) + " cannot be stored in safetensors");
}

TensorMap TensorsFromSafetensors(const SafetensorsFile& file) {
  TensorMap out;
  for (const SafetensorsTensor& t : file.tensors) {
    torch::Tensor x = torch::empty(t.shape, torch::TensorOptions().dtype(ToTorchDtype(t.dtype)));
    if (t.nbytes()) std::memcpy(x.data_ptr(), file.Bytes(t), t.nbytes());
    out.emplace(t.name, std::move(x));
  }
  return out;
}

TensorMap LoadTensorFile(const std::string& path, std::map<std::string, std::string>* metadata) {
  const SafetensorsFile file = ReadSafetensors(path);
  if (metadata) *metadata = file.metadata;
  return TensorsFromSafetensors(file);
}

void SaveTensorFile(const std::string& path, const std::vector<std::pair<std::string, torch::Tensor>>& tensors,
                    const std::map<std::string, std::string>& metadata) {
  std::vector<torch::Tensor> keep;  // contiguous CPU copies stay alive until the write returns
  std::vector<TensorToWrite> rows;
  keep.reserve(tensors.size());
  for (const auto& [name, tensor] : tensors) {
    if (!tensor.defined()) throw Error("safetensors file '" + path + "': tensor '" + name + "' is undefined");
    keep.push_back(tensor.detach().to(torch::kCPU).contiguous());
    const torch::Tensor& c = keep.back();
    TensorToWrite w;
    w.name = name;
    w.dtype = FromTorchDtype(c.scalar_type(), "safetensors file '" + path + "': tensor '" + name + "': ");
    w.shape.assign(c.sizes().begin(), c.sizes().end());
    w.data = c.data_ptr();
    w.nbytes = c.numel() * c.element_size();
    rows.push_back(std::move(w));
  }
  WriteSafetensors(path, rows, metadata);
}

}  // namespace lcagent
