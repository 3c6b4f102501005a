// A C-ABI wrapper around libsentencepiece, loaded with dlopen(RTLD_LOCAL | RTLD_DEEPBIND).
//
// Why: Debian's libsentencepiece.so.0 carries its own copy of protobuf-lite and exports its
// symbols. Linked into the same process as LibTorch (which loads libprotobuf.so.32 through
// libonnx_proto), those symbols interpose libprotobuf's and the process crashes during static
// initialisation. Loading sentencepiece privately, behind this C interface, keeps the two
// protobuf copies apart. See model/sentencepiece.h for the C++ side.

#include <sentencepiece_processor.h>
#include <sentencepiece_trainer.h>

#include <cstring>
#include <string>
#include <vector>

// Declared in sentencepiece's common.h, which Debian does not install.
namespace sentencepiece::logging {
int GetMinLogLevel();
void SetMinLogLevel(int v);
}  // namespace sentencepiece::logging

namespace {

void set_error(char* err, int errlen, const std::string& msg) {
  if (!err || errlen <= 0) return;
  std::strncpy(err, msg.c_str(), static_cast<size_t>(errlen) - 1);
  err[errlen - 1] = '\0';
}

}  // namespace

extern "C" {

void* cohex_spm_load(const char* path, char* err, int errlen) {
  auto* p = new sentencepiece::SentencePieceProcessor();
  auto status = p->Load(path);
  if (!status.ok()) {
    set_error(err, errlen, status.ToString());
    delete p;
    return nullptr;
  }
  return p;
}

void cohex_spm_free(void* handle) {
  delete static_cast<sentencepiece::SentencePieceProcessor*>(handle);
}

int cohex_spm_piece_size(void* handle) {
  return static_cast<sentencepiece::SentencePieceProcessor*>(handle)->GetPieceSize();
}

// Encodes `text` into piece ids. Writes at most `cap` ids to `out` and returns the total count
// (call again with a larger buffer when it exceeds `cap`), or -1 on error.
int cohex_spm_encode(void* handle, const char* text, size_t len, int* out, int cap) {
  auto* p = static_cast<sentencepiece::SentencePieceProcessor*>(handle);
  std::vector<int> ids;
  if (!p->Encode(std::string(text, len), &ids).ok()) return -1;
  for (int i = 0; i < static_cast<int>(ids.size()) && i < cap; ++i) out[i] = ids[i];
  return static_cast<int>(ids.size());
}

// The piece string of `id`; valid while the model is loaded.
const char* cohex_spm_id_to_piece(void* handle, int id) {
  return static_cast<sentencepiece::SentencePieceProcessor*>(handle)->IdToPiece(id).c_str();
}

int cohex_spm_piece_to_id(void* handle, const char* piece) {
  return static_cast<sentencepiece::SentencePieceProcessor*>(handle)->PieceToId(piece);
}

int cohex_spm_unk_id(void* handle) {
  return static_cast<sentencepiece::SentencePieceProcessor*>(handle)->unk_id();
}

// Trains a model with SentencePieceTrainer::Train(args) (the spm_train flag syntax). Returns 0
// on success, else writes the message to `err`.
int cohex_spm_train(const char* args, char* err, int errlen) {
  // The trainer logs to std::cerr, and with RTLD_DEEPBIND its std::cerr is libstdc++'s own
  // object, never constructed when the executable holds a copy-relocated std::cerr: any log
  // line segfaults (SentencePieceTrainer::Train logs "Running command" before it parses
  // --minloglevel). Only FATAL messages (which abort anyway) are let through; failures come
  // back in the status.
  const int level = sentencepiece::logging::GetMinLogLevel();
  sentencepiece::logging::SetMinLogLevel(3);
  auto status = sentencepiece::SentencePieceTrainer::Train(args);
  sentencepiece::logging::SetMinLogLevel(level);
  if (!status.ok()) {
    set_error(err, errlen, status.ToString());
    return 1;
  }
  return 0;
}

}  // extern "C"
