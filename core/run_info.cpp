#include "core/run_info.h"

#include <cstdlib>
#include <ctime>
#include <filesystem>

#include "core/file_util.h"
// Generated at build time (cmake/git_commit.cmake), so the id follows the checkout.
#include "cohex_git_commit.h"

#ifndef COHEX_VERSION
#define COHEX_VERSION "0.0.0"
#endif

namespace cohex {

const char* git_commit() { return COHEX_GIT_COMMIT; }
const char* version() { return COHEX_VERSION; }

void write_run_info(const std::string& dir,
                    const std::string& command,
                    const Json& resolved_config,
                    long long seed) {
  std::time_t now = std::time(nullptr);
  char buf[32];
  std::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%SZ", std::gmtime(&now));
  OrderedJson info;
  info["cohex_version"] = version();
  info["git_commit"] = git_commit();
  info["command"] = command;
  info["seed"] = seed;
  info["config"] = resolved_config;
  info["started_at"] = buf;
  // The environment that changes the numbers: OpenBLAS picks its kernels by CPU unless told
  // (a run with another core type trains to other weights), and the thread counts.
  OrderedJson env = OrderedJson::object();
  for (const char* name : {"OPENBLAS_CORETYPE", "OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS"}) {
    const char* value = std::getenv(name);
    env[name] = value ? OrderedJson(value) : OrderedJson();
  }
  info["environment"] = env;
  write_file_atomic(std::filesystem::path(dir) / "run_info.json", info.dump(2) + "\n");
}

}  // namespace cohex
