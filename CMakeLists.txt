cmake_minimum_required(VERSION 3.18)
project(cohex VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()

# The linker: LLD where the compiler accepts -fuse-ld=lld (Debian's lld, which
# scripts/bootstrap.sh installs with clang). It links a LibTorch-sized test executable in 0.4 s
# where GNU ld takes 1.8-2.3 s, and links are what a rebuild after a one-file change waits for.
# -DCOHEX_LLD=OFF keeps the compiler's default linker.
option(COHEX_LLD "link with LLD where the compiler accepts -fuse-ld=lld" ON)
if(COHEX_LLD)
  include(CheckLinkerFlag)
  check_linker_flag(CXX -fuse-ld=lld COHEX_HAVE_LLD)
  if(COHEX_HAVE_LLD)
    add_link_options(-fuse-ld=lld)
  endif()
endif()

# Fuzzing: scripts/fuzz.sh configures its own build folder with clang and COHEX_FUZZ,
# which instruments every library for libFuzzer, AddressSanitizer and UndefinedBehaviorSanitizer
# and builds fuzz/'s targets as libFuzzer binaries (fuzz/CMakeLists.txt).
option(COHEX_FUZZ "Build the libFuzzer targets with sanitizers (clang only)" OFF)
if(COHEX_FUZZ)
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=undefined
                      -fno-omit-frame-pointer -g -O1)
  add_link_options(-fsanitize=address,undefined)
endif()

# The Python module `cohex` (python/, docs/python.md): on by default where Debian's Python 3
# headers and pybind11 are found. It links the same static libraries into a shared extension,
# so they are compiled as position-independent code (-fPIC) when it is built.
option(COHEX_PYTHON "Build the Python module cohex (python/) where Python 3 and pybind11 are found"
       ON)
if(COHEX_PYTHON AND NOT COHEX_FUZZ)
  # Debian's interpreter first: its python3-numpy, python3-pytest and python3-sklearn are the ones
  # the module and its tests use (another python3 may come first on PATH).
  if(NOT Python3_EXECUTABLE AND EXISTS /usr/bin/python3)
    set(Python3_EXECUTABLE /usr/bin/python3)
  endif()
  find_package(Python3 COMPONENTS Interpreter Development.Module)
  if(Python3_FOUND)
    set(PYBIND11_FINDPYTHON ON)
    find_package(pybind11 CONFIG)
  endif()
  if(Python3_FOUND AND pybind11_FOUND)
    set(CMAKE_POSITION_INDEPENDENT_CODE ON)
    set(COHEX_PYTHON_BUILD ON)
  else()
    message(STATUS "cohex: the Python module is not built (needs python3-dev and pybind11-dev)")
    set(COHEX_PYTHON_BUILD OFF)
  endif()
endif()

find_package(Torch REQUIRED)
find_package(nlohmann_json REQUIRED)
find_package(CLI11 REQUIRED)
find_package(fmt REQUIRED)
find_package(GTest REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(SENTENCEPIECE REQUIRED IMPORTED_TARGET sentencepiece)

# Git commit baked into the binary so every run can record the code it ran. Regenerated on
# every build (not at configure time) so it never goes stale.
set(COHEX_GENERATED_DIR ${CMAKE_BINARY_DIR}/generated)
add_custom_target(cohex_git_commit
                  COMMAND ${CMAKE_COMMAND} -DSRC=${CMAKE_SOURCE_DIR}
                          -DOUT=${COHEX_GENERATED_DIR}/cohex_git_commit.h
                          -P ${CMAKE_SOURCE_DIR}/cmake/git_commit.cmake
                  BYPRODUCTS ${COHEX_GENERATED_DIR}/cohex_git_commit.h
                  COMMENT "Recording the git commit")

enable_testing()
include(GoogleTest)
# The test sources' own code is compiled without optimisation: what they test is
# the libraries, built as the build type says; a test's own code is assertions and small
# fixtures, and -O3 more than doubled its compile time (a batch of six datagen tests: 26.9 s
# at -O3, 11.8 s at -O0). The time a test takes is spent in the libraries (docs/development.md, Building).
set(COHEX_TEST_CXX_FLAGS -O0 CACHE STRING "extra compile flags of the test executables' sources")
include(cmake/torch_sources.cmake)

# cohex_library(NAME DIR DEPS...): one library per top-level folder, built from every
# DIR/*.cpp that is not a test. Tests (DIR/*_test.cpp) become one executable each; the label
# is taken from the file name: *_golden_test.cpp -> golden, *_integration_test.cpp ->
# integration, otherwise unit.
function(cohex_library name dir)
  file(GLOB srcs CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/${dir}/*.cpp)
  list(FILTER srcs EXCLUDE REGEX "_test\\.cpp$")
  if(srcs)
    add_library(${name} STATIC ${srcs})
    cohex_unity_batches(${name} ${srcs})
    cohex_torch_pch(${name} cohex_torch_pch)
    target_include_directories(${name} PUBLIC ${CMAKE_SOURCE_DIR})
    target_link_libraries(${name} PUBLIC ${ARGN})
    target_compile_options(${name} PRIVATE -Wall -Wextra)
  else()
    # A folder with headers only (or not yet written) is an interface library.
    add_library(${name} INTERFACE)
    target_include_directories(${name} INTERFACE ${CMAKE_SOURCE_DIR})
    target_link_libraries(${name} INTERFACE ${ARGN})
  endif()
endfunction()

# CTest runs each test through the fork server's client (tests/test_zygote.h), which
# gtest_discover_tests takes from CROSSCOMPILING_EMULATOR: a test then starts in milliseconds
# instead of paying LibTorch's start-up (about 0.6 s) again. -DCOHEX_TEST_ZYGOTE=OFF: each
# test in a process of its own, as before.
option(COHEX_TEST_ZYGOTE "run each test in a fork of an initialised test executable" ON)
function(cohex_test_zygote exe)
  if(COHEX_TEST_ZYGOTE)
    set_target_properties(${exe} PROPERTIES CROSSCOMPILING_EMULATOR
                                            ${CMAKE_BINARY_DIR}/cohex_test_run)
    add_dependencies(${exe} cohex_test_run)
  endif()
endfunction()

# cohex_tests(DIR LIBS...): the tests of one folder, DIR/*_test.cpp, linked into one
# executable per label (DIR_unit_tests, DIR_golden_tests, DIR_integration_tests) rather than one
# per file: linking a LibTorch-sized binary costs far more than compiling a test, so 47 links
# became 15. CTest still sees every test by its GoogleTest name. The label comes from
# the file name: *_golden_test.cpp -> golden, *_integration_test.cpp -> integration, otherwise
# unit. Sources are compiled in unity batches (cmake/torch_sources.cmake).
function(cohex_tests dir)
  set(libs ${ARGN})
  file(GLOB tests CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/${dir}/*_test.cpp)
  set(unit_srcs)
  set(golden_srcs)
  set(integration_srcs)
  foreach(t ${tests})
    get_filename_component(tname ${t} NAME_WE)
    if(tname MATCHES "_golden_test$")
      list(APPEND golden_srcs ${t})
    elseif(tname MATCHES "_integration_test$")
      list(APPEND integration_srcs ${t})
    else()
      list(APPEND unit_srcs ${t})
    endif()
  endforeach()
  foreach(label unit golden integration)
    set(srcs ${${label}_srcs})
    if(NOT srcs)
      continue()
    endif()
    set(exe ${dir}_${label}_tests)
    add_executable(${exe} ${srcs})
    target_link_libraries(${exe} PRIVATE ${libs} cohex_testing cohex_test_main)
    cohex_unity_batches(${exe} ${srcs})
    target_compile_options(${exe} PRIVATE ${COHEX_TEST_CXX_FLAGS})
    cohex_torch_pch(${exe} cohex_torch_pch_tests)
    cohex_test_zygote(${exe})
    target_compile_definitions(${exe} PRIVATE COHEX_BINARY="$<TARGET_FILE:cohex>"
                               COHEX_SOURCE_DIR="${CMAKE_SOURCE_DIR}"
                               COHEX_BUILD_DIR="${CMAKE_BINARY_DIR}")
    # Only tests that run the CLI need the binary built first.
    foreach(t ${srcs})
      file(READ ${t} body)
      if(body MATCHES "run_cohex")
        add_dependencies(${exe} cohex)
        if(COHEX_TEST_ZYGOTE)
          add_dependencies(${exe} cohex_test_cli)
        endif()
        break()
      endif()
    endforeach()
    gtest_discover_tests(${exe} PROPERTIES LABELS ${label} DISCOVERY_TIMEOUT 60)
  endforeach()
endfunction()

# SHA-256 from Nettle (core/sha256.cpp); CRC-32 of PyTorch's zip entries from zlib
# (model/pytorch_bin.cpp).
pkg_check_modules(NETTLE REQUIRED IMPORTED_TARGET nettle)
find_package(ZLIB REQUIRED)
cohex_library(cohex_core core nlohmann_json::nlohmann_json fmt::fmt PkgConfig::NETTLE)
add_dependencies(cohex_core cohex_git_commit)
target_include_directories(cohex_core PRIVATE ${COHEX_GENERATED_DIR})
target_compile_definitions(cohex_core PRIVATE COHEX_SOURCE_DIR="${CMAKE_SOURCE_DIR}"
                           COHEX_VERSION="${PROJECT_VERSION}")
# libsentencepiece bundles protobuf-lite and clashes with LibTorch's libprotobuf in one link
# map, so it is linked only into this shim, which cohex loads privately with dlopen.
add_library(cohex_spm SHARED model/spm_shim/spm_shim.cpp)
target_link_libraries(cohex_spm PRIVATE PkgConfig::SENTENCEPIECE sentencepiece_train)
set_target_properties(cohex_spm PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})
# On the one source that needs it (a source with its own definitions is compiled outside the
# unity batches); set before cohex_library, which batches by it.
set_source_files_properties(model/sentencepiece.cpp PROPERTIES COMPILE_DEFINITIONS
                            COHEX_SPM_SHIM_PATH="$<TARGET_FILE:cohex_spm>")
cohex_library(cohex_model model cohex_core ${TORCH_LIBRARIES} ${CMAKE_DL_LIBS} ZLIB::ZLIB)
add_dependencies(cohex_model cohex_spm)
# The data layer (records, pairs, file formats, split), the paper's labelling rules over the
# symbolic world, and the counterfactual generator: generator -> rules -> data -> core.
cohex_library(cohex_data data cohex_core)
cohex_library(cohex_rules rules cohex_data)
cohex_library(cohex_generator generator cohex_rules)
cohex_library(cohex_eval eval cohex_model cohex_rules)
cohex_library(cohex_train train cohex_model cohex_eval)
# c10d's Gloo process group (train/distributed.cpp): ProcessGroupGloo.hpp declares it
# only with these set, as PyTorch's own build does; the Gloo headers are Debian's libgloo-dev.
target_compile_definitions(cohex_train PRIVATE USE_C10D_GLOO USE_DISTRIBUTED)
# Orchestration of whole runs (split -> train -> eval, experiments, quickstart).
cohex_library(cohex_pipeline pipeline cohex_train cohex_eval cohex_generator)
# Coherent explanations of one episode (composition, refinement, the figure).
cohex_library(cohex_explain explain cohex_model cohex_generator cohex_eval)
# `cohex serve` (serve/): HTTP on Debian's cpp-httplib, which is built with OpenSSL, zlib and
# Brotli: its pkg-config flags (CPPHTTPLIB_*_SUPPORT) must match, or the classes' layouts differ.
# serve/openapi.json and serve/page.html (GET /) are compiled in as strings (serve_openapi.h,
# serve_page.h, regenerated when they change).
pkg_check_modules(HTTPLIB REQUIRED IMPORTED_TARGET cpp-httplib)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/serve/openapi.json
                                                               ${CMAKE_SOURCE_DIR}/serve/page.html)
file(READ ${CMAKE_SOURCE_DIR}/serve/openapi.json COHEX_OPENAPI_JSON)
configure_file(${CMAKE_SOURCE_DIR}/cmake/serve_openapi.h.in ${COHEX_GENERATED_DIR}/serve_openapi.h
               @ONLY)
file(READ ${CMAKE_SOURCE_DIR}/serve/page.html COHEX_PAGE_HTML)
configure_file(${CMAKE_SOURCE_DIR}/cmake/serve_page.h.in ${COHEX_GENERATED_DIR}/serve_page.h @ONLY)
cohex_library(cohex_serve serve cohex_explain PkgConfig::HTTPLIB)
target_include_directories(cohex_serve PRIVATE ${COHEX_GENERATED_DIR})

# The command line is a library (argument parsing only) behind two mains: the `cohex`
# executable and, for the tests, its fork server (tests/cohex_zygote.cpp).
file(GLOB cli_srcs CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/cli/*.cpp)
list(REMOVE_ITEM cli_srcs ${CMAKE_SOURCE_DIR}/cli/cohex_main.cpp)
add_library(cohex_cli STATIC ${cli_srcs})
target_include_directories(cohex_cli PUBLIC ${CMAKE_SOURCE_DIR})
target_link_libraries(cohex_cli PUBLIC cohex_serve cohex_explain cohex_pipeline cohex_train cohex_eval
                      cohex_generator cohex_model CLI11::CLI11)
target_compile_options(cohex_cli PRIVATE -Wall -Wextra)
cohex_unity_batches(cohex_cli ${cli_srcs})
cohex_torch_pch(cohex_cli cohex_torch_pch)
add_executable(cohex cli/cohex_main.cpp)
target_link_libraries(cohex PRIVATE cohex_cli)
set_target_properties(cohex PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})

# Test helpers (finding ../shared, running the CLI).
add_library(cohex_testing STATIC tests/testing.cpp)
target_include_directories(cohex_testing PUBLIC ${CMAKE_SOURCE_DIR})
target_link_libraries(cohex_testing PUBLIC cohex_core GTest::gtest)
target_compile_definitions(cohex_testing PRIVATE COHEX_SOURCE_DIR="${CMAKE_SOURCE_DIR}"
                           COHEX_BINARY="$<TARGET_FILE:cohex>")

# main() of the test executables (GoogleTest's, behind the fork server), and the server's
# client, which needs nothing but libc.
add_library(cohex_test_zygote STATIC tests/test_zygote.cpp)
target_include_directories(cohex_test_zygote PUBLIC ${CMAKE_SOURCE_DIR})
add_library(cohex_test_main STATIC tests/test_main.cpp)
target_link_libraries(cohex_test_main PUBLIC cohex_test_zygote GTest::gtest)
add_executable(cohex_test_run tests/test_zygote_client.cpp)
target_include_directories(cohex_test_run PRIVATE ${CMAKE_SOURCE_DIR})
set_target_properties(cohex_test_run PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})
# The CLI behind the same fork server: cohex_zygote runs cohex::cli::run_command_line in a
# fork of an initialised process, and cohex_test_cli is the client built for it, which tests
# run instead of `cohex` (testing::cohex_command): a command then starts in milliseconds, not
# LibTorch's 0.6 s. Tests that signal or time a cohex process run the binary itself.
if(COHEX_TEST_ZYGOTE)
  add_executable(cohex_zygote tests/cohex_zygote.cpp)
  target_link_libraries(cohex_zygote PRIVATE cohex_cli cohex_test_zygote)
  set_target_properties(cohex_zygote PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})
  add_executable(cohex_test_cli tests/test_zygote_client.cpp)
  target_include_directories(cohex_test_cli PRIVATE ${CMAKE_SOURCE_DIR})
  target_compile_definitions(cohex_test_cli PRIVATE COHEX_ZYGOTE_EXE="$<TARGET_FILE:cohex_zygote>"
                             COHEX_ZYGOTE_ARGV0="$<TARGET_FILE:cohex>")
  set_target_properties(cohex_test_cli PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})
  add_dependencies(cohex_test_cli cohex cohex_zygote)
  target_compile_definitions(cohex_testing PRIVATE
                             COHEX_TEST_CLI="$<TARGET_FILE:cohex_test_cli>")
endif()
# A test executable that reports where it ran (tests/test_zygote_integration_test.cpp).
add_executable(cohex_zygote_probe tests/zygote_probe.cpp)
target_link_libraries(cohex_zygote_probe PRIVATE cohex_test_main)
set_target_properties(cohex_zygote_probe PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})

cohex_tests(core cohex_core)
cohex_tests(data cohex_data)
# Some rules tests label generated data, so their executables link the generator (the rules
# library itself does not).
cohex_tests(rules cohex_generator)
cohex_tests(generator cohex_generator)
cohex_tests(model cohex_model)
cohex_tests(eval cohex_eval)
cohex_tests(train cohex_train)
cohex_tests(pipeline cohex_pipeline)
cohex_tests(explain cohex_explain)
cohex_tests(serve cohex_serve)
# The screenshot check decodes Chromium's PNG with zlib (explain/png_check.h).
target_link_libraries(explain_integration_tests PRIVATE ZLIB::ZLIB)
target_link_libraries(pipeline_integration_tests PRIVATE ZLIB::ZLIB)  # html_report's screenshot
cohex_tests(tests cohex_pipeline)
# The examples test's table of every documented command (tests/readme_examples.h).
target_sources(tests_integration_tests PRIVATE tests/readme_examples.cpp)
add_dependencies(tests_integration_tests cohex_zygote_probe cohex_test_run)
add_subdirectory(fuzz)
if(COHEX_PYTHON_BUILD)
  add_subdirectory(python)
endif()
# TempDirs.FuzzReplayLeavesNoScratchFolder runs it; the fuzz build (COHEX_FUZZ) has none.
if(TARGET fuzz_replay)
  add_dependencies(tests_integration_tests fuzz_replay)
endif()

# Install: `cmake --install build --prefix DIR` puts the binary in DIR/bin, the
# SentencePiece shim it dlopens in DIR/lib/cohex (model/sentencepiece.cpp looks there) and the
# configs it reads in DIR/share/cohex/configs (core/paths.h configs_dir()), so the installed
# cohex runs from any working directory without the source tree.
include(GNUInstallDirs)
install(TARGETS cohex RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(TARGETS cohex_spm LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}/cohex)
install(DIRECTORY configs/ DESTINATION ${CMAKE_INSTALL_DATADIR}/cohex/configs)
install(FILES README.md DESTINATION ${CMAKE_INSTALL_DOCDIR})
# The README links into docs/, so the installed README's links resolve beside it.
install(DIRECTORY docs/ DESTINATION ${CMAKE_INSTALL_DOCDIR}/docs)
# `cohex serve` as a systemd service (docs/serve.md): /usr/lib/systemd/system in the .deb
# (prefix /usr), where systemd finds system units.
install(FILES packaging/cohex-serve.service DESTINATION lib/systemd/system)

# `cpack -G DEB` (run in build/) makes cohex_<version>_amd64.deb. Its dependencies are the
# runtime packages of what scripts/bootstrap.sh installs (libtorch1.13 brings the rest of
# LibTorch's own); libopenblas0-pthread because Debian's LibTorch is ~20x slower on the
# reference BLAS.
set(CPACK_PACKAGE_NAME cohex)
set(CPACK_PACKAGE_VENDOR "cohex")
set(CPACK_PACKAGE_CONTACT "cohex developers")
set(CPACK_PACKAGE_DESCRIPTION_SUMMARY
    "Coherence assessment of multimodal explanations of robot failures (LibTorch)")
set(CPACK_PACKAGING_INSTALL_PREFIX /usr)
set(CPACK_DEBIAN_FILE_NAME DEB-DEFAULT)
set(CPACK_DEBIAN_PACKAGE_SECTION science)
set(CPACK_DEBIAN_PACKAGE_DEPENDS
    "libtorch1.13, libsentencepiece0, libfmt9, libnettle8, zlib1g, libopenblas0-pthread, libgoogle-glog0v6, libgflags2.2, libprotobuf32, libcpp-httplib0.11, libstdc++6")
# With the Python module, one package per component: cohex (everything above) and
# python3-cohex (the package cohex for Debian's python3 3.11, which needs cohex's configs and
# SentencePiece shim, found beside /usr/bin: /usr/share/cohex/configs, /usr/lib/cohex).
if(COHEX_PYTHON_BUILD)
  set(CPACK_DEB_COMPONENT_INSTALL ON)
  set(CPACK_COMPONENTS_ALL Unspecified python)
  set(CPACK_DEBIAN_UNSPECIFIED_PACKAGE_NAME cohex)
  set(CPACK_DEBIAN_PYTHON_PACKAGE_NAME python3-cohex)
  set(CPACK_DEBIAN_PYTHON_PACKAGE_SECTION python)
  set(CPACK_DEBIAN_PYTHON_PACKAGE_DEPENDS
      "cohex (= ${PROJECT_VERSION}), python3 (>= 3.11), python3 (<< 3.12), python3-numpy")
endif()
include(CPack)
