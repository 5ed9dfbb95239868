#include "planner/sentencepiece_tokenizer.h"

#include <dlfcn.h>
#include <unistd.h>

#include <climits>
#include <cstdlib>
#include <filesystem>

#include "core/assets.h"
#include "core/error.h"

namespace lcagent {
namespace {

constexpr const char* kShimName = "liblcagent_sentencepiece.so";

// The shim's C entry points, resolved once per process and immutable afterwards.
struct ShimApi {
  void* (*load)(const char*, char*, size_t) = nullptr;
  void (*free)(void*) = nullptr;
  int (*encode)(void*, const char*, size_t, const int**, size_t*, char*, size_t) = nullptr;
  int (*decode)(void*, const int*, size_t, const char**, size_t*, char*, size_t) = nullptr;
  int (*piece_size)(void*) = nullptr;
  int (*eos_id)(void*) = nullptr;
  int (*pad_id)(void*) = nullptr;
  int (*unk_id)(void*) = nullptr;
  std::string error;  // non-empty when the shim could not be loaded
};

template <typename F>
void Resolve(void* lib, const char* name, F* fn, std::string* error) {
  *fn = reinterpret_cast<F>(dlsym(lib, name));
  if (!*fn && error->empty()) error->assign(std::string("symbol ") + name + " missing");
}

const ShimApi& Shim() {
  static const ShimApi api = [] {
    ShimApi a;
    const std::string path = SentencePieceShimPath();
    // RTLD_DEEPBIND: sentencepiece binds its bundled protobuf-lite before the process's
    // libprotobuf; RTLD_LOCAL: its symbols never interpose anyone else's.
#if defined(__SANITIZE_ADDRESS__)
    constexpr bool kCanDeepBind = false;
#else
    constexpr bool kCanDeepBind = true;
#endif
    if (!kCanDeepBind) {
      // AddressSanitizer refuses RTLD_DEEPBIND, and without it sentencepiece binds libtorch's
      // protobuf and crashes in its first parse (measured: SEGV in protobuf's arena): refuse instead.
      a.error = "the SentencePiece tokenizer cannot load in an AddressSanitizer build (it needs RTLD_DEEPBIND, "
                "which AddressSanitizer refuses); use the ordinary build for --planner t5";
      return a;
    }
    void* lib = dlopen(path.c_str(), RTLD_NOW | RTLD_LOCAL | RTLD_DEEPBIND);
    if (!lib) {
      const char* e = dlerror();
      a.error = "cannot load the SentencePiece shim '" + path + "' (" + (e ? e : "?") +
                "); set LCAGENT_SENTENCEPIECE_SHIM to the path of " + kShimName;
      return a;
    }
    Resolve(lib, "lcagent_spm_load", &a.load, &a.error);
    Resolve(lib, "lcagent_spm_free", &a.free, &a.error);
    Resolve(lib, "lcagent_spm_encode", &a.encode, &a.error);
    Resolve(lib, "lcagent_spm_decode", &a.decode, &a.error);
    Resolve(lib, "lcagent_spm_piece_size", &a.piece_size, &a.error);
    Resolve(lib, "lcagent_spm_eos_id", &a.eos_id, &a.error);
    Resolve(lib, "lcagent_spm_pad_id", &a.pad_id, &a.error);
    Resolve(lib, "lcagent_spm_unk_id", &a.unk_id, &a.error);
    if (!a.error.empty()) a.error = "SentencePiece shim '" + path + "': " + a.error + "; rebuild lcagent";
    return a;
  }();
  if (!api.error.empty()) throw Error(api.error);
  return api;
}

}  // namespace

std::string SentencePieceShimPath() {
  if (const char* env = std::getenv("LCAGENT_SENTENCEPIECE_SHIM"); env && *env) return env;
  char exe[PATH_MAX];
  const ssize_t n = readlink("/proc/self/exe", exe, sizeof(exe) - 1);
  if (n > 0) {
    const std::filesystem::path next = std::filesystem::path(std::string(exe, n)).parent_path() / kShimName;
    if (std::filesystem::exists(next)) return next.string();
  }
  if (std::string installed = InstalledPath(std::string("lib/lcagent/") + kShimName); !installed.empty()) return installed;
  return LCAGENT_SENTENCEPIECE_SHIM;
}

SentencePieceTokenizer::SentencePieceTokenizer(const std::string& model_path) : path_(model_path) {
  if (!std::filesystem::exists(model_path)) {
    throw Error("tokenizer: '" + model_path + "' does not exist; a T5 model directory holds spiece.model");
  }
  const ShimApi& api = Shim();
  char err[512] = {0};
  handle_ = api.load(model_path.c_str(), err, sizeof(err));
  if (!handle_) throw Error("tokenizer: cannot load SentencePiece model '" + model_path + "': " + err);
  vocab_size_ = api.piece_size(handle_);
  eos_id_ = api.eos_id(handle_);
  pad_id_ = api.pad_id(handle_);
  unk_id_ = api.unk_id(handle_);
}

SentencePieceTokenizer::~SentencePieceTokenizer() {
  if (handle_) Shim().free(handle_);
}

std::vector<int64_t> SentencePieceTokenizer::EncodeRaw(std::string_view text) const {
  std::lock_guard<std::mutex> lock(mu_);
  const int* ids = nullptr;
  size_t n = 0;
  char err[512] = {0};
  if (Shim().encode(handle_, text.data(), text.size(), &ids, &n, err, sizeof(err)) != 0) {
    throw Error("tokenizer '" + path_ + "': encode failed: " + err);
  }
  return std::vector<int64_t>(ids, ids + n);
}

std::vector<int64_t> SentencePieceTokenizer::Encode(std::string_view text) const {
  if (eos_id_ < 0) throw Error("tokenizer '" + path_ + "': the model has no EOS piece, which T5 needs");
  std::vector<int64_t> ids = EncodeRaw(text);
  ids.push_back(eos_id_);
  return ids;
}

std::string SentencePieceTokenizer::Decode(const std::vector<int64_t>& ids) const {
  std::vector<int> keep;
  for (int64_t id : ids) {
    if (id == pad_id_ || id == eos_id_ || id < 0 || id >= vocab_size_) continue;
    keep.push_back(static_cast<int>(id));
  }
  std::lock_guard<std::mutex> lock(mu_);
  const char* text = nullptr;
  size_t len = 0;
  char err[512] = {0};
  if (Shim().decode(handle_, keep.data(), keep.size(), &text, &len, err, sizeof(err)) != 0) {
    throw Error("tokenizer '" + path_ + "': decode failed: " + err);
  }
  return std::string(text, len);
}

}  // namespace lcagent
