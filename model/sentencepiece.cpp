#include "model/sentencepiece.h"

#include <dlfcn.h>
#include <unistd.h>

#include <mutex>

#include "core/error.h"

#ifndef COHEX_SPM_SHIM_PATH
#define COHEX_SPM_SHIM_PATH "libcohex_spm.so"
#endif

namespace cohex::model {
namespace {

#ifdef COHEX_SPM_NO_DEEPBIND
// AddressSanitizer refuses RTLD_DEEPBIND (its interceptors must see every call). The fuzz build's
// tokenizer targets (fuzz/CMakeLists.txt) hold no LibTorch, so there is no second protobuf to
// keep SentencePiece's apart from.
constexpr int kDeepBind = 0;
#else
constexpr int kDeepBind = RTLD_DEEPBIND;
#endif

struct ShimApi {
  void* (*load)(const char*, char*, int) = nullptr;
  void (*free)(void*) = nullptr;
  int (*piece_size)(void*) = nullptr;
  int (*encode)(void*, const char*, size_t, int*, int) = nullptr;
  const char* (*id_to_piece)(void*, int) = nullptr;
  int (*piece_to_id)(void*, const char*) = nullptr;
  int (*unk_id)(void*) = nullptr;
  int (*train)(const char*, char*, int) = nullptr;
};

// The shim is looked for next to the running binary first (a copied build), then where
// `cmake --install` puts it (<prefix>/lib/cohex/ for <prefix>/bin/cohex), then at the path it
// was built to.
const ShimApi& shim() {
  static ShimApi api;
  static std::once_flag once;
  std::call_once(once, [] {
    std::string candidates[3];
    char exe[4096];
    ssize_t n = ::readlink("/proc/self/exe", exe, sizeof exe - 1);
    if (n > 0) {
      exe[n] = '\0';
      std::string dir(exe);
      dir = dir.substr(0, dir.rfind('/') + 1);  // ".../bin/"
      candidates[0] = dir + "libcohex_spm.so";
      candidates[1] = dir + "../lib/cohex/libcohex_spm.so";
    }
    candidates[2] = COHEX_SPM_SHIM_PATH;
    void* h = nullptr;
    std::string errors;
    for (const auto& c : candidates) {
      if (c.empty()) continue;
      h = ::dlopen(c.c_str(), RTLD_NOW | RTLD_LOCAL | kDeepBind);
      if (h) break;
      errors += std::string(" ") + ::dlerror();
    }
    if (!h) throw UserError("cannot load the SentencePiece shim libcohex_spm.so:" + errors);
    auto sym = [h](const char* name) {
      void* s = ::dlsym(h, name);
      if (!s) throw UserError(std::string("libcohex_spm.so lacks ") + name);
      return s;
    };
    api.load = reinterpret_cast<decltype(api.load)>(sym("cohex_spm_load"));
    api.free = reinterpret_cast<decltype(api.free)>(sym("cohex_spm_free"));
    api.piece_size = reinterpret_cast<decltype(api.piece_size)>(sym("cohex_spm_piece_size"));
    api.encode = reinterpret_cast<decltype(api.encode)>(sym("cohex_spm_encode"));
    api.id_to_piece = reinterpret_cast<decltype(api.id_to_piece)>(sym("cohex_spm_id_to_piece"));
    api.piece_to_id = reinterpret_cast<decltype(api.piece_to_id)>(sym("cohex_spm_piece_to_id"));
    api.unk_id = reinterpret_cast<decltype(api.unk_id)>(sym("cohex_spm_unk_id"));
    api.train = reinterpret_cast<decltype(api.train)>(sym("cohex_spm_train"));
  });
  return api;
}

}  // namespace

SentencePiece::SentencePiece(const std::filesystem::path& path) {
  if (!std::filesystem::exists(path)) throw UserError(path.string() + ": file not found");
  char err[1024] = {0};
  handle_ = shim().load(path.c_str(), err, sizeof err);
  if (!handle_) throw UserError(path.string() + ": not a SentencePiece model (" + err + ")");
}

SentencePiece::~SentencePiece() {
  if (handle_) shim().free(handle_);
}

std::vector<int> SentencePiece::encode(const std::string& text) const {
  std::vector<int> ids(text.size() + 16);
  int n =
      shim().encode(handle_, text.data(), text.size(), ids.data(), static_cast<int>(ids.size()));
  if (n < 0) throw UserError("SentencePiece failed to encode text");
  if (n > static_cast<int>(ids.size())) {
    ids.resize(n);
    n = shim().encode(handle_, text.data(), text.size(), ids.data(), n);
  }
  ids.resize(n);
  return ids;
}

std::string SentencePiece::id_to_piece(int id) const { return shim().id_to_piece(handle_, id); }

int SentencePiece::piece_to_id(const std::string& piece) const {
  return shim().piece_to_id(handle_, piece.c_str());
}

int SentencePiece::piece_size() const { return shim().piece_size(handle_); }

int SentencePiece::unk_id() const { return shim().unk_id(handle_); }

void SentencePiece::train(const std::string& flags) {
  char err[2048] = {0};
  if (shim().train(flags.c_str(), err, sizeof err) != 0) {
    throw UserError(std::string("SentencePiece training failed: ") + err);
  }
}

}  // namespace cohex::model
