// A C shim over libsentencepiece, built as its own shared library and loaded with
// dlopen(RTLD_LOCAL | RTLD_DEEPBIND) by planner/sentencepiece_tokenizer.cc.
//
// Why: Debian's libsentencepiece.so.0 bundles protobuf-lite and exports its symbols. Linked into a
// process that also loads libprotobuf.so.32 (libtorch -> onnx), the two copies interpose each
// other and the process crashes in protobuf's static initialisers before main(). Loading
// sentencepiece privately, with its own symbols bound first, keeps the two copies apart.
#include <cstring>
#include <string>
#include <vector>

#include <sentencepiece_processor.h>

namespace {

struct Handle {
  sentencepiece::SentencePieceProcessor sp;
  std::vector<int> ids;  // last Encode result
  std::string text;      // last Decode / IdToPiece result
};

void SetError(char* err, size_t len, const std::string& msg) {
  if (!err || len == 0) return;
  std::strncpy(err, msg.c_str(), len - 1);
  err[len - 1] = '\0';
}

}  // namespace

extern "C" {

// Loads a model; nullptr and a message in `err` on failure.
__attribute__((visibility("default"))) void* lcagent_spm_load(const char* path, char* err, size_t err_len) {
  auto* h = new Handle;
  const auto status = h->sp.Load(path);
  if (!status.ok()) {
    SetError(err, err_len, status.ToString());
    delete h;
    return nullptr;
  }
  return h;
}

// Frees a handle from lcagent_spm_load.
__attribute__((visibility("default"))) void lcagent_spm_free(void* handle) { delete static_cast<Handle*>(handle); }

// Encodes text to ids; *ids points into the handle until the next call. Returns 0 on success.
__attribute__((visibility("default"))) int lcagent_spm_encode(void* handle, const char* text, size_t len,
                                                              const int** ids, size_t* n, char* err, size_t err_len) {
  auto* h = static_cast<Handle*>(handle);
  h->ids.clear();
  const auto status = h->sp.Encode(std::string_view(text, len), &h->ids);
  if (!status.ok()) {
    SetError(err, err_len, status.ToString());
    return 1;
  }
  *ids = h->ids.data();
  *n = h->ids.size();
  return 0;
}

// Decodes ids to text; *text points into the handle until the next call. Returns 0 on success.
__attribute__((visibility("default"))) int lcagent_spm_decode(void* handle, const int* ids, size_t n,
                                                              const char** text, size_t* len, char* err,
                                                              size_t err_len) {
  auto* h = static_cast<Handle*>(handle);
  h->text.clear();
  const auto status = h->sp.Decode(std::vector<int>(ids, ids + n), &h->text);
  if (!status.ok()) {
    SetError(err, err_len, status.ToString());
    return 1;
  }
  *text = h->text.c_str();
  *len = h->text.size();
  return 0;
}

// Vocabulary size and the special ids (-1 when the model has none).
__attribute__((visibility("default"))) int lcagent_spm_piece_size(void* handle) {
  return static_cast<Handle*>(handle)->sp.GetPieceSize();
}
__attribute__((visibility("default"))) int lcagent_spm_eos_id(void* handle) { return static_cast<Handle*>(handle)->sp.eos_id(); }
__attribute__((visibility("default"))) int lcagent_spm_pad_id(void* handle) { return static_cast<Handle*>(handle)->sp.pad_id(); }
__attribute__((visibility("default"))) int lcagent_spm_unk_id(void* handle) { return static_cast<Handle*>(handle)->sp.unk_id(); }

}  // extern "C"
