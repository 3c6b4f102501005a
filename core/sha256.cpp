// SHA-256 (FIPS 180-4) from Nettle (Debian's nettle-dev), behind cohex's hex-string interface.

#include "core/sha256.h"

#include <nettle/sha2.h>

#include <array>
#include <fstream>

#include "core/error.h"

namespace cohex {

namespace {

std::string hex_digest(sha256_ctx* ctx) {
  std::array<uint8_t, SHA256_DIGEST_SIZE> digest{};
  sha256_digest(ctx, digest.size(), digest.data());
  static const char* const kHex = "0123456789abcdef";
  std::string out;
  out.reserve(2 * digest.size());
  for (uint8_t byte : digest) {
    out += kHex[byte >> 4];
    out += kHex[byte & 0xf];
  }
  return out;
}

}  // namespace

std::string sha256_hex(const std::string& data) {
  sha256_ctx ctx;
  sha256_init(&ctx);
  sha256_update(&ctx, data.size(), reinterpret_cast<const uint8_t*>(data.data()));
  return hex_digest(&ctx);
}

std::string sha256_file_hex(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw UserError(path + ": cannot open file");
  sha256_ctx ctx;
  sha256_init(&ctx);
  std::array<char, 1 << 16> buffer{};
  while (in.read(buffer.data(), buffer.size()) || in.gcount() > 0) {
    sha256_update(&ctx, static_cast<size_t>(in.gcount()),
                  reinterpret_cast<const uint8_t*>(buffer.data()));
  }
  if (in.bad()) throw UserError(path + ": cannot read file");
  return hex_digest(&ctx);
}

}  // namespace cohex
