// Structured inputs for the HDF5 fuzz targets. Mutating an HDF5 file's bytes mostly exercises
// libhdf5's own parser (and its checksums stop most mutations early); the readers' logic (counts
// that disagree, shapes and types that do not fit the layout, values out of range, headers that
// claim far more data than the file holds) is reached far more often by a valid file whose
// content is hostile. So an HDF5 target reads its input either as a whole file (raw mode) or as a
// recipe (FuzzedDataProvider) of edits applied to a valid file written by the project's own
// writer: datasets replaced by others of any type and shape, rows claimed without data (the
// extent grown, no chunk written), attributes set to other values and types, links removed.
#pragma once

#include <fuzzer/FuzzedDataProvider.h>
#include <hdf5.h>

#include <algorithm>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <limits>
#include <string>
#include <vector>

#include "core/error.h"
#include "io/hdf5_file.h"

namespace lcagent::fuzz {

// The names a recipe picks from: the layout's datasets, groups and attribute keys.
struct Hdf5Names {
  std::vector<std::string> datasets;
  std::vector<std::string> objects;  // groups and datasets that hold attributes ("/" included)
  std::vector<std::string> keys;     // attribute names
};

namespace recipe_detail {

inline std::string Pick(FuzzedDataProvider& in, const std::vector<std::string>& names) {
  if (names.empty() || in.ConsumeIntegralInRange<int>(0, 7) == 0) return in.ConsumeRandomLengthString(16);
  return names[in.ConsumeIntegralInRange<size_t>(0, names.size() - 1)];
}

// A value for a count attribute: small, edge, or any.
inline int64_t Count(FuzzedDataProvider& in) {
  switch (in.ConsumeIntegralInRange<int>(0, 4)) {
    case 0: return in.ConsumeIntegralInRange<int64_t>(-2, 12);
    case 1: return std::numeric_limits<int64_t>::max();
    case 2: return std::numeric_limits<int64_t>::min();
    case 3: return int64_t{1} << in.ConsumeIntegralInRange<int>(20, 62);
    default: return in.ConsumeIntegral<int64_t>();
  }
}

// Replaces dataset `name` by one of a random type and a small random shape, filled from the input.
inline void WriteDataset(H5File& f, FuzzedDataProvider& in, const std::string& name) {
  const int rank = in.ConsumeIntegralInRange<int>(1, 5);
  std::vector<int64_t> shape;
  size_t n = 1;
  for (int i = 0; i < rank; ++i) {
    shape.push_back(in.ConsumeIntegralInRange<int64_t>(i == 0 ? 0 : 1, i == 0 ? 12 : 6));
    n *= static_cast<size_t>(shape.back());
  }
  auto fill = [&](auto zero) {
    using T = decltype(zero);
    std::vector<T> v(n, zero);
    const std::vector<uint8_t> bytes = in.ConsumeBytes<uint8_t>(n * sizeof(T));
    if (!bytes.empty()) std::memcpy(v.data(), bytes.data(), bytes.size());
    f.Write<T>(name, shape, v.data());
  };
  switch (in.ConsumeIntegralInRange<int>(0, 3)) {
    case 0: fill(uint8_t{0}); break;
    case 1: fill(float{0}); break;
    case 2: fill(int64_t{0}); break;
    default: fill(double{0}); break;
  }
}

// Edits that need the C API (the file closed by H5File first): rows claimed without data, links removed.
inline void RawEdit(const std::string& path, FuzzedDataProvider& in, const Hdf5Names& names) {
  const hid_t file = H5Fopen(path.c_str(), H5F_ACC_RDWR, H5P_DEFAULT);
  if (file < 0) return;
  if (in.ConsumeBool()) {
    const std::string name = Pick(in, names.datasets);
    const hid_t ds = H5Lexists(file, name.c_str(), H5P_DEFAULT) > 0 ? H5Dopen2(file, name.c_str(), H5P_DEFAULT) : -1;
    if (ds >= 0) {
      const hid_t space = H5Dget_space(ds);
      std::vector<hsize_t> dims(static_cast<size_t>(std::max(0, H5Sget_simple_extent_ndims(space))));
      H5Sget_simple_extent_dims(space, dims.data(), nullptr);
      H5Sclose(space);
      if (!dims.empty()) {
        // Every dataset H5File writes has an unlimited first dimension: claim rows never written.
        // At most 2^20 rows (gigabytes for an image dataset, far past any file here): libhdf5 1.10's
        // H5Dset_extent visits every chunk index of the new extent, so 2^50 rows of one-frame chunks
        // kept the harness itself busy past the 25 s timeout (two timeouts of the 10-minute run).
        dims[0] = in.ConsumeBool() ? dims[0] + in.ConsumeIntegralInRange<hsize_t>(1, 300)
                                   : hsize_t{1} << in.ConsumeIntegralInRange<int>(12, 20);
        H5Dset_extent(ds, dims.data());
      }
      H5Dclose(ds);
    }
  } else {
    const std::string name = Pick(in, in.ConsumeBool() ? names.datasets : names.objects);
    if (name != "/" && H5Lexists(file, name.c_str(), H5P_DEFAULT) > 0) H5Ldelete(file, name.c_str(), H5P_DEFAULT);
  }
  H5Fclose(file);
  H5Eclear2(H5E_DEFAULT);
}

}  // namespace recipe_detail

// Applies up to eight edits from `in` to the HDF5 file at `path` (a valid file of the layout that
// `names` describes). An edit the writer refuses is skipped: the recipe builds hostile input,
// and only the reader under test is being checked.
inline void ApplyHdf5Recipe(const std::string& path, FuzzedDataProvider& in, const Hdf5Names& names) {
  using namespace recipe_detail;
  H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);  // the C API edits may fail; HDF5 need not print why
  const int edits = in.ConsumeIntegralInRange<int>(1, 8);
  for (int i = 0; i < edits && in.remaining_bytes() > 0; ++i) {
    const int op = in.ConsumeIntegralInRange<int>(0, 5);
    if (op == 5) {
      RawEdit(path, in, names);
      continue;
    }
    try {
      H5File f = H5File::OpenReadWrite(path);
      const std::string object = Pick(in, names.objects), key = Pick(in, names.keys);
      switch (op) {
        case 0: WriteDataset(f, in, Pick(in, names.datasets)); break;
        case 1: f.SetIntAttribute(object, key, Count(in)); break;
        case 2: f.SetStringAttribute(object, key, in.ConsumeRandomLengthString(64)); break;
        case 3: f.SetDoubleAttribute(object, key, in.ConsumeFloatingPoint<double>()); break;
        default: {
          std::vector<double> values(in.ConsumeIntegralInRange<size_t>(0, 4));
          for (double& v : values) v = in.ConsumeFloatingPoint<double>();
          f.SetDoublesAttribute(object, key, values);
        }
      }
      f.Close();
    } catch (const Error&) {
    }
  }
}

}  // namespace lcagent::fuzz
