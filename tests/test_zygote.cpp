#include "tests/test_zygote.h"

#include <poll.h>
#include <signal.h>
#include <sys/socket.h>
#include <sys/syscall.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <iostream>
#include <string>
#include <vector>

#include "tests/test_zygote_protocol.h"

extern char** environ;

namespace cohex::testing {
namespace {

// What the test process needs of a request, kept alive until it exits.
struct Request {
  std::string cwd;
  std::vector<std::string> argv;
  std::vector<std::string> env;
  int fds[3] = {-1, -1, -1};
};

// Reads one request and its three descriptors from `conn`; false when malformed.
bool read_request(int conn, Request* r) {
  uint64_t length = 0;
  char control[CMSG_SPACE(3 * sizeof(int))] = {};
  iovec iov{&length, sizeof length};
  msghdr msg{};
  msg.msg_iov = &iov;
  msg.msg_iovlen = 1;
  msg.msg_control = control;
  msg.msg_controllen = sizeof control;
  ssize_t n;
  do {
    n = ::recvmsg(conn, &msg, MSG_CMSG_CLOEXEC | MSG_WAITALL);
  } while (n < 0 && errno == EINTR);
  if (n != static_cast<ssize_t>(sizeof length)) return false;
  cmsghdr* c = CMSG_FIRSTHDR(&msg);
  if (!c || c->cmsg_type != SCM_RIGHTS || c->cmsg_len != CMSG_LEN(3 * sizeof(int))) return false;
  std::memcpy(r->fds, CMSG_DATA(c), 3 * sizeof(int));
  if (length > (64u << 20)) return false;
  std::string body(length, '\0');
  if (!zygote::read_all(conn, body.data(), body.size())) return false;
  std::vector<std::string> s;
  if (!zygote::decode(body, &s) || s.size() < 2) return false;
  r->cwd = s[0];
  char* end = nullptr;
  const unsigned long argc = std::strtoul(s[1].c_str(), &end, 10);
  if (*end != '\0' || argc == 0 || argc > s.size() - 2) return false;
  r->argv.assign(s.begin() + 2, s.begin() + 2 + static_cast<long>(argc));
  r->env.assign(s.begin() + 2 + static_cast<long>(argc), s.end());
  return true;
}

// Only the user who runs the server may ask it to run anything.
bool same_user(int conn) {
  ucred cred{};
  socklen_t len = sizeof cred;
  return ::getsockopt(conn, SOL_SOCKET, SO_PEERCRED, &cred, &len) == 0 && cred.uid == ::getuid();
}

// In the test process: the request's streams, directory and environment, then `run`.
[[noreturn]] void become_test(Request& r, const std::function<int(int, char**)>& run) {
  ::setpgid(0, 0);
  for (int i = 0; i < 3; ++i) {
    ::dup2(r.fds[i], i);  // dup2 clears FD_CLOEXEC on the copy
    ::close(r.fds[i]);
  }
  if (::chdir(r.cwd.c_str()) != 0) {
    std::fprintf(stderr, "cohex test zygote: cannot enter %s\n", r.cwd.c_str());
    std::_Exit(70);
  }
  ::clearenv();
  for (std::string& e : r.env) ::putenv(e.data());  // r outlives the process
  ::signal(SIGCHLD, SIG_DFL);
  ::signal(SIGPIPE, SIG_DFL);
  std::vector<char*> argv;
  for (std::string& a : r.argv) argv.push_back(a.data());
  argv.push_back(nullptr);
  const int code = run(static_cast<int>(r.argv.size()), argv.data());
  // Ended without static destructors: LibTorch's deregister every operator one by one (about
  // 0.3 s, as long as the rest of a small test), and nothing of cohex's or GoogleTest's runs
  // at exit (no atexit handlers; gtest writes its reports before RUN_ALL_TESTS returns).
  std::cout.flush();
  std::cerr.flush();
  std::fflush(nullptr);
  std::_Exit(code);
}

// The keeper of one request: forks the test process, then waits for whichever comes first,
// its end (the status goes to the client) or the client's (the test's group is killed).
[[noreturn]] void keep(int conn, const std::function<int(int, char**)>& run) {
  ::signal(SIGCHLD, SIG_DFL);  // the server ignores it; the keeper waits for its child
  static Request r;
  if (!same_user(conn) || !read_request(conn, &r)) std::_Exit(2);
  const pid_t child = ::fork();
  if (child < 0) std::_Exit(71);
  if (child == 0) {
    ::close(conn);
    become_test(r, run);
  }
  ::setpgid(child, child);  // also here, so that the kill below cannot miss the group
  for (int fd : r.fds) ::close(fd);
  // The test has started: from here on a lost connection means the client must not run it
  // again (before this byte it may: nothing has run).
  const char started = 's';
  zygote::write_all(conn, &started, 1);
  // Its pid, for the client to pass on the signals it gets (a kill -TERM of a server command).
  const auto pid = static_cast<int32_t>(child);
  zygote::write_all(conn, &pid, sizeof pid);
  const int pidfd = static_cast<int>(::syscall(SYS_pidfd_open, child, 0));
  int status = 0;
  if (pidfd >= 0) {
    pollfd p[2] = {{conn, POLLIN, 0}, {pidfd, POLLIN, 0}};
    for (;;) {
      const int n = ::poll(p, 2, -1);
      if (n < 0 && errno == EINTR) continue;
      if (p[1].revents) break;  // the test process ended
      if (p[0].revents) {       // the client hung up (or sent more, which it never does)
        ::kill(-child, SIGKILL);
        ::waitpid(child, nullptr, 0);
        std::_Exit(0);
      }
    }
  }
  while (::waitpid(child, &status, 0) < 0 && errno == EINTR) {
  }
  // Whatever the test left running in its group (e.g. a cohex it started) goes with it.
  ::kill(-child, SIGKILL);
  const auto s = static_cast<int32_t>(status);
  zygote::write_all(conn, &s, sizeof s);
  std::_Exit(0);
}

int serve(const std::string& name, const std::function<int(int, char**)>& run) {
  const int listener = ::socket(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC, 0);
  if (listener < 0) return 70;
  socklen_t len = 0;
  const sockaddr_un addr = zygote::address_of(name, &len);
  // Another client started a server for this socket first: it serves, this one is not needed.
  if (::bind(listener, reinterpret_cast<const sockaddr*>(&addr), len) != 0) return 0;
  if (::listen(listener, 64) != 0) return 70;
  ::signal(SIGCHLD, SIG_IGN);  // keepers are reaped by the kernel
  ::signal(SIGPIPE, SIG_IGN);
  for (;;) {
    pollfd p{listener, POLLIN, 0};
    const int n = ::poll(&p, 1, kIdleSeconds * 1000);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) return 0;  // idle: nothing left to serve
    const int conn = ::accept4(listener, nullptr, nullptr, SOCK_CLOEXEC);
    if (conn < 0) continue;
    const pid_t keeper = ::fork();
    if (keeper == 0) {
      ::close(listener);
      keep(conn, run);
    }
    ::close(conn);
  }
}

}  // namespace

int zygote_main(int argc, char** argv, const std::function<int(int, char**)>& run) {
  const char* name = std::getenv(kZygoteVariable);
  if (!name || !*name || std::string(name) == "off") return run(argc, argv);
  const std::string socket_name = name;
  ::unsetenv(kZygoteVariable);
  return serve(socket_name, run);
}

}  // namespace cohex::testing
