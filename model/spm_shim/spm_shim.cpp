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
#include <exception>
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

// No exception may leave these C functions (it would end the process with std::terminate):
// libsentencepiece mostly reports errors by status, but not all. A model file with a piece of
// length zero makes its trie builder (darts_clone) throw from inside Load (found by the
// tokenizer_sentencepiece fuzz target), so every entry point that reads outside data
// turns an exception into its error return.
void* cohex_spm_load(const char* path, char* err, int errlen) {
  auto* p = new sentencepiece::SentencePieceProcessor();
  try {
    auto status = p->Load(path);
    if (status.ok()) return p;
    set_error(err, errlen, status.ToString());
  } catch (const std::exception& e) {
    set_error(err, errlen, e.what());
  } catch (...) {
    set_error(err, errlen, "unknown error while loading the model");
  }
  delete p;
  return nullptr;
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
  try {
    if (!p->Encode(std::string(text, len), &ids).ok()) return -1;
  } catch (...) {
    return -1;
  }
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
  std::string failure;
  try {
    auto status = sentencepiece::SentencePieceTrainer::Train(args);
    if (!status.ok()) failure = status.ToString();
  } catch (const std::exception& e) {
    failure = e.what();
  } catch (...) {
    failure = "unknown error while training";
  }
  sentencepiece::logging::SetMinLogLevel(level);
  if (!failure.empty()) {
    set_error(err, errlen, failure);
    return 1;
  }
  return 0;
}

}  // extern "C"
