#pragma once
// Test helper: decodes an 8-bit, non-interlaced PNG (what Chromium's --screenshot writes) with
// zlib and counts its distinct pixel colours, so that a test can tell a drawn page from a blank
// one. Header-only; link ZLIB::ZLIB.

#include <zlib.h>

#include <cstdint>
#include <cstdlib>
#include <set>
#include <string>
#include <vector>

namespace cohex::explain::testing {

/// What decode_png found.
struct PngInfo {
  std::string error;  // "" when decoded
  uint32_t width = 0;
  uint32_t height = 0;
  size_t distinct_colours = 0;  // counted up to `cap`
};

inline uint32_t png_be32(const std::string& s, size_t at) {
  return (static_cast<uint32_t>(static_cast<unsigned char>(s[at])) << 24) |
         (static_cast<uint32_t>(static_cast<unsigned char>(s[at + 1])) << 16) |
         (static_cast<uint32_t>(static_cast<unsigned char>(s[at + 2])) << 8) |
         static_cast<uint32_t>(static_cast<unsigned char>(s[at + 3]));
}

/// Decodes `bytes` and counts distinct colours (up to `cap`).
inline PngInfo decode_png(const std::string& bytes, size_t cap = 4096) {
  PngInfo info;
  if (bytes.size() < 8 || bytes.compare(0, 8, "\x89PNG\r\n\x1a\n") != 0) {
    info.error = "not a PNG (bad signature)";
    return info;
  }
  std::string idat;
  int depth = 0, colour = -1, interlace = 0;
  for (size_t at = 8; at + 12 <= bytes.size();) {
    uint32_t len = png_be32(bytes, at);
    std::string type = bytes.substr(at + 4, 4);
    if (at + 12 + len > bytes.size()) {
      info.error = "truncated chunk " + type;
      return info;
    }
    if (type == "IHDR") {
      info.width = png_be32(bytes, at + 8);
      info.height = png_be32(bytes, at + 12);
      depth = static_cast<unsigned char>(bytes[at + 16]);
      colour = static_cast<unsigned char>(bytes[at + 17]);
      interlace = static_cast<unsigned char>(bytes[at + 20]);
    } else if (type == "IDAT") {
      idat += bytes.substr(at + 8, len);
    } else if (type == "IEND") {
      break;
    }
    at += 12 + len;
  }
  int channels = colour == 2 ? 3 : colour == 6 ? 4 : colour == 0 ? 1 : colour == 4 ? 2 : 0;
  if (depth != 8 || channels == 0 || interlace != 0 || info.width == 0 || info.height == 0) {
    info.error = "unsupported PNG (depth " + std::to_string(depth) + ", colour type " +
                 std::to_string(colour) + ", interlace " + std::to_string(interlace) + ")";
    return info;
  }
  const size_t stride = static_cast<size_t>(info.width) * static_cast<size_t>(channels);
  std::vector<unsigned char> raw((stride + 1) * info.height);
  uLongf raw_len = static_cast<uLongf>(raw.size());
  if (uncompress(raw.data(), &raw_len, reinterpret_cast<const Bytef*>(idat.data()),
                 static_cast<uLong>(idat.size())) != Z_OK ||
      raw_len != raw.size()) {
    info.error = "IDAT does not inflate to " + std::to_string(raw.size()) + " bytes";
    return info;
  }
  std::vector<unsigned char> prev(stride, 0), cur(stride);
  std::set<uint32_t> colours;
  const size_t bpp = static_cast<size_t>(channels);
  for (uint32_t y = 0; y < info.height; ++y) {
    const unsigned char* row = &raw[y * (stride + 1)];
    unsigned char filter = row[0];
    for (size_t x = 0; x < stride; ++x) {
      int a = x >= bpp ? cur[x - bpp] : 0, b = prev[x], c = x >= bpp ? prev[x - bpp] : 0;
      int v = row[1 + x];
      switch (filter) {
        case 1:
          v += a;
          break;
        case 2:
          v += b;
          break;
        case 3:
          v += (a + b) / 2;
          break;
        case 4: {
          int p = a + b - c, pa = std::abs(p - a), pb = std::abs(p - b), pc = std::abs(p - c);
          v += (pa <= pb && pa <= pc) ? a : pb <= pc ? b : c;
          break;
        }
        default:
          break;
      }
      cur[x] = static_cast<unsigned char>(v & 0xFF);
    }
    for (size_t x = 0; x + bpp <= stride && colours.size() < cap; x += bpp) {
      uint32_t px = 0;
      for (size_t k = 0; k < bpp; ++k) px = (px << 8) | cur[x + k];
      colours.insert(px);
    }
    prev.swap(cur);
  }
  info.distinct_colours = colours.size();
  return info;
}

}  // namespace cohex::explain::testing
