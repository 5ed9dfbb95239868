// Length-checked byte messages of plain values (episodes, MPI requests and replies): a writer that
// appends, a reader that checks every length against the message and names it in its errors.
// The byte order is the machine's: messages travel between copies of one binary.
#pragma once

#include <cstdint>
#include <cstring>
#include <string>
#include <utility>
#include <vector>

#include "core/error.h"

namespace lcagent {

// Appends trivially copyable values to `out`.
class ByteWriter {
 public:
  // One value, as its bytes.
  template <typename T>
  void Put(const T& v) {
    const auto* p = reinterpret_cast<const uint8_t*>(&v);
    out.insert(out.end(), p, p + sizeof(T));
  }
  // A length-prefixed byte range.
  void PutBytes(const uint8_t* p, size_t n) {
    Put<uint64_t>(n);
    out.insert(out.end(), p, p + n);
  }
  void PutBytes(const std::vector<uint8_t>& v) { PutBytes(v.data(), v.size()); }
  void PutString(const std::string& s) { PutBytes(reinterpret_cast<const uint8_t*>(s.data()), s.size()); }
  // An element count, then the elements.
  template <typename T>
  void PutVector(const std::vector<T>& v) {
    Put<uint64_t>(v.size());
    const auto* p = reinterpret_cast<const uint8_t*>(v.data());
    out.insert(out.end(), p, p + v.size() * sizeof(T));
  }
  std::vector<uint8_t> out;
};

// Reads what ByteWriter wrote; throws lcagent::Error "<what> of N bytes is truncated or corrupt: ...".
class ByteReader {
 public:
  ByteReader(const uint8_t* bytes, size_t size, std::string what) : p_(bytes), size_(size), what_(std::move(what)) {}
  template <typename T>
  T Get() {
    Need(sizeof(T));
    T v;
    std::memcpy(&v, p_ + pos_, sizeof(T));
    pos_ += sizeof(T);
    return v;
  }
  // A length-prefixed byte range, as a pointer into the message.
  std::pair<const uint8_t*, size_t> GetBytes() {
    const uint64_t n = Get<uint64_t>();
    Need(n);
    const uint8_t* at = p_ + pos_;
    pos_ += n;
    return {at, static_cast<size_t>(n)};
  }
  std::string GetString() {
    const auto [p, n] = GetBytes();
    return std::string(reinterpret_cast<const char*>(p), n);
  }
  // What PutVector wrote.
  template <typename T>
  std::vector<T> GetVector() {
    const uint64_t n = Get<uint64_t>();
    if (n > (size_ - pos_) / sizeof(T)) Fail("a vector of " + std::to_string(n) + " elements does not fit");
    std::vector<T> v(n);
    if (n) std::memcpy(v.data(), p_ + pos_, n * sizeof(T));
    pos_ += n * sizeof(T);
    return v;
  }
  void ExpectEnd() const {
    if (pos_ != size_) Fail(std::to_string(size_ - pos_) + " trailing bytes");
  }
  [[noreturn]] void Fail(const std::string& what) const {
    throw Error(what_ + " of " + std::to_string(size_) + " bytes is truncated or corrupt: " + what + " at byte " +
                std::to_string(pos_));
  }

 private:
  void Need(uint64_t n) const {
    if (size_ - pos_ < n) Fail(std::to_string(n) + " bytes do not fit");
  }
  const uint8_t* p_;
  size_t size_;
  size_t pos_ = 0;
  std::string what_;
};

}  // namespace lcagent
