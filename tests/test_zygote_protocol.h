#pragma once
// The wire format shared by the test fork server (tests/test_zygote.cpp) and its client
// (tests/test_zygote_client.cpp); see tests/test_zygote.h. Plain POSIX, no LibTorch, no cohex
// libraries: the client must start in a millisecond.

#include <sys/socket.h>
#include <sys/un.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <string>
#include <vector>

namespace cohex::testing::zygote {

/// An abstract socket address (sun_path[0] == '\0') for `name`.
inline sockaddr_un address_of(const std::string& name, socklen_t* length) {
  sockaddr_un a{};
  a.sun_family = AF_UNIX;
  const size_t n = std::min(name.size(), sizeof(a.sun_path) - 1);
  std::memcpy(a.sun_path + 1, name.data(), n);
  *length = static_cast<socklen_t>(offsetof(sockaddr_un, sun_path) + 1 + n);
  return a;
}

/// Writes all of `data`, retrying on EINTR; false on any other error.
inline bool write_all(int fd, const void* data, size_t size) {
  const char* p = static_cast<const char*>(data);
  while (size > 0) {
    const ssize_t n = ::send(fd, p, size, MSG_NOSIGNAL);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) return false;
    p += n;
    size -= static_cast<size_t>(n);
  }
  return true;
}

/// Reads exactly `size` bytes, retrying on EINTR; false at end of stream or on error.
inline bool read_all(int fd, void* data, size_t size) {
  char* p = static_cast<char*>(data);
  while (size > 0) {
    const ssize_t n = ::recv(fd, p, size, 0);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) return false;
    p += n;
    size -= static_cast<size_t>(n);
  }
  return true;
}

/// The request body: each string as u32 length + bytes.
inline std::string encode(const std::vector<std::string>& strings) {
  std::string out;
  for (const std::string& s : strings) {
    const auto n = static_cast<uint32_t>(s.size());
    out.append(reinterpret_cast<const char*>(&n), sizeof n);
    out += s;
  }
  return out;
}

/// The strings of a request body; false when it is malformed.
inline bool decode(const std::string& body, std::vector<std::string>* strings) {
  size_t at = 0;
  while (at < body.size()) {
    uint32_t n = 0;
    if (body.size() - at < sizeof n) return false;
    std::memcpy(&n, body.data() + at, sizeof n);
    at += sizeof n;
    if (body.size() - at < n) return false;
    strings->emplace_back(body, at, n);
    at += n;
  }
  return true;
}

}  // namespace cohex::testing::zygote
