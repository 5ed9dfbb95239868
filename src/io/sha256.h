// SHA-256 of files and buffers (OpenSSL EVP), to check user-supplied model files against known sums.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>

namespace lcagent {

// Lower-case hex SHA-256 of a buffer.
std::string Sha256Hex(const void* data, std::size_t size);

// Lower-case hex SHA-256 of a file's bytes; throws lcagent::Error naming the path if it cannot be read.
std::string Sha256File(const std::string& path);

}  // namespace lcagent
