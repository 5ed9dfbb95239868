#include "agent/episode.h"

#include <cstring>
#include <string>

#include "core/error.h"

namespace lcagent::agent {
namespace {

constexpr uint32_t kMagic = 0x4c434550;  // "LCEP"

class Writer {
 public:
  template <typename T>
  void Put(const T& v) {
    const auto* p = reinterpret_cast<const uint8_t*>(&v);
    out_.insert(out_.end(), p, p + sizeof(T));
  }
  template <typename T>
  void PutVector(const std::vector<T>& v) {
    Put<uint64_t>(v.size());
    const auto* p = reinterpret_cast<const uint8_t*>(v.data());
    out_.insert(out_.end(), p, p + v.size() * sizeof(T));
  }
  std::vector<uint8_t> Take() { return std::move(out_); }

 private:
  std::vector<uint8_t> out_;
};

class Reader {
 public:
  Reader(const uint8_t* bytes, size_t size) : p_(bytes), size_(size) {}
  template <typename T>
  T Get() {
    Need(sizeof(T));
    T v;
    std::memcpy(&v, p_ + pos_, sizeof(T));
    pos_ += sizeof(T);
    return v;
  }
  template <typename T>
  std::vector<T> GetVector() {
    const uint64_t n = Get<uint64_t>();
    if (n > (size_ - pos_) / sizeof(T)) Fail("a vector of " + std::to_string(n) + " elements");
    std::vector<T> v(n);
    std::memcpy(v.data(), p_ + pos_, n * sizeof(T));
    pos_ += n * sizeof(T);
    return v;
  }
  bool AtEnd() const { return pos_ == size_; }
  [[noreturn]] void Fail(const std::string& what) const {
    throw Error("episode message of " + std::to_string(size_) + " bytes is truncated or corrupt: " + what +
                " does not fit at byte " + std::to_string(pos_));
  }

 private:
  void Need(size_t n) const {
    if (size_ - pos_ < n) Fail(std::to_string(n) + " bytes");
  }
  const uint8_t* p_;
  size_t size_;
  size_t pos_ = 0;
};

}  // namespace

std::vector<uint8_t> SerializeEpisodes(const std::vector<Episode>& episodes) {
  Writer w;
  w.Put(kMagic);
  w.Put<uint64_t>(episodes.size());
  for (const Episode& e : episodes) {
    w.Put(e.index);
    w.Put(e.reset_seed);
    w.PutVector(e.states);
    w.PutVector(e.truth);
    w.PutVector(e.cells);
    w.PutVector(e.embeddings);
    w.Put<int32_t>(e.embed_dim);
    w.Put<int32_t>(e.reward_step);
  }
  return w.Take();
}

std::vector<Episode> DeserializeEpisodes(const uint8_t* bytes, size_t size) {
  Reader r(bytes, size);
  if (r.Get<uint32_t>() != kMagic) r.Fail("the magic number");
  const uint64_t n = r.Get<uint64_t>();
  if (n > size) r.Fail(std::to_string(n) + " episodes");
  std::vector<Episode> episodes(n);
  for (Episode& e : episodes) {
    e.index = r.Get<int64_t>();
    e.reset_seed = r.Get<uint64_t>();
    e.states = r.GetVector<std::array<float, kStateSize>>();
    e.truth = r.GetVector<CaptionTruth>();
    e.cells = r.GetVector<int32_t>();
    e.embeddings = r.GetVector<float>();
    e.embed_dim = r.Get<int32_t>();
    e.reward_step = r.Get<int32_t>();
    const size_t obs = e.cells.size() + 1;
    if (e.states.size() != obs || e.truth.size() != obs || e.reward_step < 0 ||
        e.reward_step > static_cast<int>(e.cells.size()) || e.embed_dim < 0 ||
        e.embeddings.size() != (e.embed_dim ? obs * e.embed_dim : 0)) {
      r.Fail("episode " + std::to_string(e.index) + "'s lengths (states " + std::to_string(e.states.size()) +
             ", actions " + std::to_string(e.cells.size()) + ")");
    }
  }
  if (!r.AtEnd()) r.Fail("trailing bytes");
  return episodes;
}

}  // namespace lcagent::agent
