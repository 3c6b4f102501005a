// cohex_test_run EXE [ARGS...]: runs the test executable EXE with ARGS through its fork server
// (tests/test_zygote.h), starting the server when none serves EXE in this environment, and
// exits as the test did (its status, or its signal). CTest calls it for every test; where no
// server can be reached it runs EXE itself, so a test never depends on the server.
// COHEX_TEST_ZYGOTE=off: always run EXE itself (e.g. under a debugger).
//
// Built with COHEX_ZYGOTE_EXE and COHEX_ZYGOTE_ARGV0 (cohex_test_cli ARGS...), it does the same
// for the command line: `cohex ARGS` runs in a fork of COHEX_ZYGOTE_EXE (tests/cohex_zygote.cpp)
// with argv[0] the cohex executable's path, as a direct run has it, and where no server can be
// reached that executable runs itself. Two differences from the test executables' client: the
// server's identity leaves out COHEX_* variables, which cohex reads only in main (never during
// static initialisation), so COHEX_FAULT_INJECT=N does not start a server per N; and
// the idle-thread variables are set unless given (below), which is what cohex's model commands
// re-execute themselves to get (cli/main.cpp) and which libgomp and OpenBLAS read only at the
// server's start.

#include <fcntl.h>
#include <signal.h>
#include <sys/socket.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <climits>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <thread>
#include <vector>

#include "core/idle_threads.h"
#include "tests/test_zygote.h"
#include "tests/test_zygote_protocol.h"

extern char** environ;

namespace {
namespace zygote = cohex::testing::zygote;
using cohex::testing::kZygoteVariable;

// How long a server may take to start (the first LibTorch start on a loaded machine).
constexpr auto kStartTimeout = std::chrono::seconds(120);

[[noreturn]] void run_directly(char** argv) {
  ::execv(argv[0], argv);
  std::fprintf(stderr, "cohex_test_run: cannot run %s: %s\n", argv[0], std::strerror(errno));
  std::_Exit(127);
}

// The environment without the server variable, sorted (the test process gets it as it is).
std::vector<std::string> environment() {
  std::vector<std::string> env;
  const std::string var = std::string(kZygoteVariable) + "=";
  for (char** e = environ; *e; ++e) {
    if (std::string(*e).rfind(var, 0) != 0) env.emplace_back(*e);
  }
  std::sort(env.begin(), env.end());
  return env;
}

// Whether `entry` is part of a server's identity: all but what a shell sets per command (the
// working directory it was in, the command it ran), which static initialisation does not read
// and which differs between runs of one executable from a shell.
bool identifies_server(const std::string& entry) {
#ifdef COHEX_ZYGOTE_EXE
  if (entry.rfind("COHEX_", 0) == 0) return false;
#endif
  return entry.rfind("PWD=", 0) != 0 && entry.rfind("OLDPWD=", 0) != 0 && entry.rfind("_=", 0) != 0;
}

// FNV-1a: the socket name only has to differ when the executable or environment does.
uint64_t fnv1a(const std::string& s, uint64_t h = 1469598103934665603ULL) {
  for (unsigned char c : s) h = (h ^ c) * 1099511628211ULL;
  return h;
}

// The server's name for this executable file (path, inode, size, mtime) and environment;
// empty when the file cannot be read.
std::string socket_name(const char* exe, const std::vector<std::string>& env) {
  char real[PATH_MAX];
  struct stat st {};
  if (!::realpath(exe, real) || ::stat(real, &st) != 0) return "";
  std::string key = real;
  key += '\n' + std::to_string(st.st_dev) + ':' + std::to_string(st.st_ino) + ':' +
         std::to_string(st.st_size) + ':' + std::to_string(st.st_mtim.tv_sec) + '.' +
         std::to_string(st.st_mtim.tv_nsec);
  for (const std::string& e : env) {
    if (identifies_server(e)) key += '\n' + e;
  }
  char hex[17];
  std::snprintf(hex, sizeof hex, "%016llx", static_cast<unsigned long long>(fnv1a(key)));
  return "cohex-test-zygote-" + std::to_string(::getuid()) + "-" + hex;
}

int connect_to(const std::string& name) {
  const int fd = ::socket(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC, 0);
  if (fd < 0) return -1;
  socklen_t len = 0;
  const sockaddr_un addr = zygote::address_of(name, &len);
  if (::connect(fd, reinterpret_cast<const sockaddr*>(&addr), len) == 0) return fd;
  ::close(fd);
  return -1;
}

// Starts EXE as the server of `name`: its own session, no inherited descriptors (CTest waits
// for its pipes to close), the client's environment plus the server variable.
pid_t start_server(const char* exe, const std::string& name, const std::vector<std::string>& env) {
  const pid_t pid = ::fork();
  if (pid != 0) return pid;
  ::setsid();
  const int null = ::open("/dev/null", O_RDWR);
  for (int i = 0; i < 3; ++i) ::dup2(null, i);
  ::close_range(3, ~0U, 0);
  std::vector<std::string> server_env = env;
  server_env.push_back(std::string(kZygoteVariable) + "=" + name);
  std::vector<char*> envp;
  for (std::string& e : server_env) envp.push_back(e.data());
  envp.push_back(nullptr);
  char* argv[] = {const_cast<char*>(exe), nullptr};
  ::execve(exe, argv, envp.data());
  std::_Exit(127);
}

// A connection to the server of `name`, starting it if needed; -1 when none comes up.
int connect_or_start(const char* exe,
                     const std::string& name,
                     const std::vector<std::string>& env) {
  int fd = connect_to(name);
  if (fd >= 0) return fd;
  const pid_t server = start_server(exe, name, env);
  if (server < 0) return -1;
  const auto until = std::chrono::steady_clock::now() + kStartTimeout;
  bool exited = false;
  while (std::chrono::steady_clock::now() < until) {
    fd = connect_to(name);
    if (fd >= 0) return fd;
    // A server that exits without serving: another one won the bind (keep trying to reach
    // it, briefly) or it failed to start.
    if (!exited && ::waitpid(server, nullptr, WNOHANG) == server) {
      exited = true;
      const auto brief = std::chrono::steady_clock::now() + std::chrono::seconds(5);
      if (brief < until) {
        while (std::chrono::steady_clock::now() < brief) {
          fd = connect_to(name);
          if (fd >= 0) return fd;
          std::this_thread::sleep_for(std::chrono::milliseconds(5));
        }
        return -1;
      }
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  return -1;
}

bool send_request(int fd, const std::string& body) {
  const auto length = static_cast<uint64_t>(body.size());
  int fds[3] = {0, 1, 2};
  char control[CMSG_SPACE(sizeof fds)] = {};
  iovec iov{const_cast<uint64_t*>(&length), sizeof length};
  msghdr msg{};
  msg.msg_iov = &iov;
  msg.msg_iovlen = 1;
  msg.msg_control = control;
  msg.msg_controllen = sizeof control;
  cmsghdr* c = CMSG_FIRSTHDR(&msg);
  c->cmsg_level = SOL_SOCKET;
  c->cmsg_type = SCM_RIGHTS;
  c->cmsg_len = CMSG_LEN(sizeof fds);
  std::memcpy(CMSG_DATA(c), fds, sizeof fds);
  ssize_t n;
  do {
    n = ::sendmsg(fd, &msg, MSG_NOSIGNAL);
  } while (n < 0 && errno == EINTR);
  return n == static_cast<ssize_t>(sizeof length) &&
         zygote::write_all(fd, body.data(), body.size());
}

// Ends this process as the test ended: the same exit code, or the same signal.
[[noreturn]] void end_as(int status) {
  if (WIFSIGNALED(status)) {
    const int sig = WTERMSIG(status);
    ::signal(sig, SIG_DFL);
    ::raise(sig);
    std::_Exit(128 + sig);
  }
  std::_Exit(WIFEXITED(status) ? WEXITSTATUS(status) : 70);
}

// The test process, once started, and the signals passed on to it.
volatile sig_atomic_t forward_to = 0;
constexpr int kForwarded[] = {SIGTERM, SIGINT, SIGHUP, SIGQUIT, SIGUSR1, SIGUSR2};

void forward(int sig) {
  if (forward_to > 0) ::kill(static_cast<pid_t>(forward_to), sig);
}

void forward_signals_to(pid_t pid) {
  forward_to = pid;
  struct sigaction a {};
  a.sa_handler = forward;
  a.sa_flags = SA_RESTART;
  sigemptyset(&a.sa_mask);
  for (int sig : kForwarded) ::sigaction(sig, &a, nullptr);
}

// Runs `argv` (argv[0] the program as the child sees it) in a fork of the server executable
// `exe`, or `argv` itself where no server can be reached.
int run(const char* exe, int argc, char** argv) {
  const char* mode = std::getenv(kZygoteVariable);
  if (mode && std::string(mode) == "off") run_directly(argv);
  const std::vector<std::string> env = environment();
  const std::string name = socket_name(exe, env);
  if (name.empty()) run_directly(argv);
  char cwd[PATH_MAX];
  if (!::getcwd(cwd, sizeof cwd)) run_directly(argv);
  std::vector<std::string> strings = {cwd, std::to_string(argc)};
  strings.insert(strings.end(), argv, argv + argc);
  strings.insert(strings.end(), env.begin(), env.end());
  const std::string body = zygote::encode(strings);
  // A server may close between our connect and its accept (it was idle); nothing ran then, so
  // try once more, then run the test here.
  for (int attempt = 0; attempt < 2; ++attempt) {
    const int fd = connect_or_start(exe, name, env);
    if (fd < 0) break;
    char started = 0;
    if (!send_request(fd, body) || !zygote::read_all(fd, &started, 1)) {
      ::close(fd);
      continue;
    }
    int32_t pid = 0, status = 0;
    if (zygote::read_all(fd, &pid, sizeof pid) && pid > 0) forward_signals_to(pid);
    if (!zygote::read_all(fd, &status, sizeof status)) {
      std::fprintf(stderr, "cohex_test_run: the fork server of %s ended during the run\n", exe);
      return 70;
    }
    end_as(status);
  }
  run_directly(argv);
}

}  // namespace

int main(int argc, char** argv) {
  // Idle worker threads that sleep rather than spin, as the CLI sets for its model commands
  // (cli/main.cpp; `serve` there keeps OpenBLAS's polling, here it sleeps too): libgomp and
  // OpenBLAS read these when they load, so they are set here, before the server or the test
  // executable starts. Under `ctest -j` a spinning pool takes cores from the test beside it. A
  // value from the environment is kept.
  cohex::set_idle_thread_defaults();
#ifdef COHEX_ZYGOTE_EXE
  std::vector<char*> args = {const_cast<char*>(COHEX_ZYGOTE_ARGV0)};
  args.insert(args.end(), argv + 1, argv + argc);
  args.push_back(nullptr);
  return run(COHEX_ZYGOTE_EXE, argc, args.data());
#else
  if (argc < 2) {
    std::fprintf(stderr, "usage: cohex_test_run EXE [ARGS...]\n");
    return 2;
  }
  return run(argv[1], argc - 1, argv + 1);
#endif
}
