// fuzz_replay: the fuzz targets as a plain executable (no clang, no libFuzzer), for ctest.
//
//   fuzz_replay TARGET DIR...     runs TARGET on every file under the DIRs (or on a file given;
//                                 a missing DIR is skipped), as libFuzzer runs a crash input; fails
//                                 if any input breaks the target's invariant or throws anything but
//                                 a clean UserError, or if there is no input at all
//   fuzz_replay --list            the targets
//   fuzz_replay --write-seeds DIR writes the binary seed inputs (seed_writer.cpp)
//
// Each fuzz/*_fuzz.cpp defines LLVMFuzzerTestOneInput; fuzz/CMakeLists.txt compiles it here
// with that name defined to cohex_fuzz_<target>, so that one link serves every target.

#include <algorithm>
#include <cstdio>
#include <cstring>
#include <exception>
#include <filesystem>
#include <string>
#include <vector>

#include "core/file_util.h"
#include "fuzz/fuzz_util.h"
#include "tests/test_zygote.h"

#define COHEX_FUZZ_TARGET(name) extern "C" int cohex_fuzz_##name(const uint8_t*, size_t);
#include "fuzz_targets.inc"
#undef COHEX_FUZZ_TARGET

namespace cohex::fuzz {
void write_seeds(const std::filesystem::path& dir);  // seed_writer.cpp
}  // namespace cohex::fuzz

namespace {
namespace fs = std::filesystem;

struct Target {
  const char* name;
  int (*run)(const uint8_t*, size_t);
};

#define COHEX_FUZZ_TARGET(name) {#name, cohex_fuzz_##name},
const Target kTargets[] = {
#include "fuzz_targets.inc"
};
#undef COHEX_FUZZ_TARGET

// A file, or the files under a folder (sorted), as libFuzzer takes either.
std::vector<fs::path> inputs_under(const fs::path& dir) {
  std::vector<fs::path> files;
  std::error_code ec;
  if (fs::is_regular_file(dir, ec)) return {dir};
  if (!fs::is_directory(dir, ec)) return files;
  for (const auto& entry : fs::recursive_directory_iterator(dir)) {
    if (entry.is_regular_file()) files.push_back(entry.path());
  }
  std::sort(files.begin(), files.end());
  return files;
}

}  // namespace

namespace {

int replay_main(int argc, char** argv) {
  if (argc == 2 && std::strcmp(argv[1], "--list") == 0) {
    for (const Target& t : kTargets) std::printf("%s\n", t.name);
    return 0;
  }
  if (argc == 3 && std::strcmp(argv[1], "--write-seeds") == 0) {
    cohex::fuzz::write_seeds(argv[2]);
    return 0;
  }
  if (argc < 2) {
    std::fprintf(stderr, "usage: fuzz_replay TARGET DIR... | --list | --write-seeds DIR\n");
    return 2;
  }
  const Target* target = nullptr;
  for (const Target& t : kTargets) {
    if (argv[1] == std::string(t.name)) target = &t;
  }
  if (!target) {
    std::fprintf(stderr, "fuzz_replay: no target %s (see --list)\n", argv[1]);
    return 2;
  }
  int inputs = 0, failed = 0;
  for (int a = 2; a < argc; ++a) {
    for (const fs::path& file : inputs_under(argv[a])) {
      const std::string bytes = cohex::read_file(file);
      ++inputs;
      try {
        target->run(reinterpret_cast<const uint8_t*>(bytes.data()), bytes.size());
      } catch (const std::exception& e) {
        ++failed;
        std::fprintf(stderr, "FAILED %s: %s\n", file.c_str(), e.what());
      } catch (...) {
        ++failed;
        std::fprintf(stderr, "FAILED %s: an exception that is not a std::exception\n",
                     file.c_str());
      }
    }
  }
  cohex::fuzz::remove_scratch();
  const cohex::fuzz::Tally& t = cohex::fuzz::tally();
  std::printf("fuzz_replay %s: %d inputs, %d failed (reads: %ld returned, %ld refused)\n",
              target->name, inputs, failed, t.read, t.refused);
  if (inputs == 0) std::fprintf(stderr, "fuzz_replay %s: no inputs found\n", target->name);
  return failed == 0 && inputs > 0 ? 0 : 1;
}

}  // namespace

// Through the fork server when CTest runs it (tests/test_zygote.h).
int main(int argc, char** argv) { return cohex::testing::zygote_main(argc, argv, replay_main); }
