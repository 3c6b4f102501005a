#!/usr/bin/env bash
# Installs cohex's build dependencies from Debian (only those missing), makes sure the authors'
# data is there (scripts/find_data.sh: found, else downloaded and sha256-checked, else one
# message saying where to put it and a stop before anything is built) and builds Release into
# build/. Idempotent: a second run installs and downloads nothing and rebuilds only what changed.
#
#   scripts/bootstrap.sh            # install + data + configure + build
#   COHEX_BUILD_DIR=out scripts/bootstrap.sh
#   COHEX_SKIP_DATA=1 scripts/bootstrap.sh   # build without the data and the golden fixtures
#                                             # (tests that read them fail)
set -euo pipefail
cd "$(dirname "$0")/.."

# chromium: the explain integration test screenshots explanation.html headlessly.
# libgloo-dev: the Gloo headers behind c10d's ProcessGroupGloo (distributed training,
# train/distributed.cpp).
# python3-torch: scripts/hf_reference.py, the Hugging Face side of `cohex bench`'s comparison
# (the same LibTorch 1.13), checked against the golden fixture by a golden test.
# nettle-dev: SHA-256 (core/sha256.cpp); zlib1g-dev: CRC-32 of PyTorch's zip entries
# (model/pytorch_bin.cpp) and PNG decoding (explain/png_check.h). curl: data/fetch.sh.
# python3-onnx: onnx.checker, which the ONNX export's test (tests/onnx_integration_test.cpp)
# runs on every export.
# libcpp-httplib-dev: the HTTP server of `cohex serve` (serve/) and the client of its tests.
# wrk and nginx-light: scripts/serve_load.sh (load, and two replicas behind nginx) and its test.
# pybind11-dev, python3-dev: the Python module `cohex` (python/, docs/python.md), built for
# Debian's /usr/bin/python3; python3-numpy its arrays; python3-pytest and python3-sklearn its
# tests (metrics compared with scikit-learn's).
packages=(cmake g++ make pkg-config git libtorch-dev libsentencepiece-dev nlohmann-json3-dev
          libcli11-dev libfmt-dev libgtest-dev libopenblas0-pthread chromium python3-torch
          libgloo-dev nettle-dev zlib1g-dev curl python3-onnx
          ninja-build pybind11-dev python3-dev python3-numpy python3-pytest python3-sklearn
          libcpp-httplib-dev wrk nginx-light)
# clang-14: the compiler of a new build folder (faster than GCC on LibTorch's headers, and its
# precompiled header pays off; docs/development.md, Building); also scripts/fuzz.sh's. Optional: where it
# cannot be installed, the build uses GCC.
# lld: the linker (CMakeLists.txt, COHEX_LLD), several times faster than GNU ld on LibTorch's
# executables; optional too: without it the compiler's default linker is used.
optional=(clang-14 lld)
# nodejs and npm: ONNX Runtime for Node.js (below), the ONNX export's test; Debian's only where
# no npm is on PATH (a Node.js installed otherwise brings its own npm).
command -v npm >/dev/null || optional+=(nodejs npm)
missing_of() {
  local p
  for p in "$@"; do
    dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || echo "$p"
  done
}
mapfile -t missing < <(missing_of "${packages[@]}")
mapfile -t missing_optional < <(missing_of "${optional[@]}")
sudo=""
[[ $(id -u) -eq 0 ]] || sudo="sudo"
if ((${#missing[@]} + ${#missing_optional[@]})); then
  echo "bootstrap: installing ${missing[*]} ${missing_optional[*]}" >&2
  $sudo apt-get update -qq
fi
if ((${#missing[@]})); then
  DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y -qq --no-install-recommends "${missing[@]}"
fi
if ((${#missing_optional[@]})); then
  DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y -qq --no-install-recommends \
    "${missing_optional[@]}" ||
    echo "bootstrap: warning: could not install ${missing_optional[*]}; building with GCC" >&2
fi

# Debian's LibTorch calls whatever libblas.so.3 points to; the reference BLAS is ~20x slower.
blas=$(readlink -f /usr/lib/x86_64-linux-gnu/libblas.so.3 2>/dev/null || true)
if [[ -n $blas && $blas != *openblas* ]]; then
  echo "bootstrap: warning: libblas.so.3 -> $blas is not OpenBLAS; LibTorch will be slow" >&2
  echo "bootstrap: fix with: update-alternatives --config libblas.so.3-x86_64-linux-gnu" >&2
fi

# The authors' data, which most tests read: without it, stop here with find_data.sh's message
# rather than build tests that would fail by the hundred.
# The same for the golden fixtures (tiny Hugging Face models with Transformers 4.27's outputs,
# which the loaders' golden tests compare against): they come with ../shared, not from a download.
if [[ ${COHEX_SKIP_DATA:-0} != 1 ]]; then
  scripts/find_data.sh >/dev/null
  fixtures=${COHEX_FIXTURES_DIR:-../shared/fixtures/hf-tiny}
  if [[ ! -f $fixtures/deberta-v3-tiny.golden.json ]]; then
    echo "bootstrap: the golden fixtures were not found at $fixtures; put the shared folder" \
      "(shared/fixtures/hf-tiny) beside this checkout or name the folder with" \
      "COHEX_FIXTURES_DIR, then run scripts/bootstrap.sh again (COHEX_SKIP_DATA=1 builds" \
      "without the data and the fixtures; the tests that read them then fail)" >&2
    exit 3
  fi
fi

build=${COHEX_BUILD_DIR:-build}
jobs=$(nproc)
# A new build folder gets Ninja (its log, .ninja_log, gives per-target times) and clang with
# the precompiled torch header (docs/development.md, Building: a clean build in about half GCC's time);
# CXX=g++ scripts/bootstrap.sh keeps GCC. A folder configured earlier keeps its generator and
# compiler, since CMake cannot switch either in place.
generator=(-G Ninja)
compiler=()
if [[ -f $build/CMakeCache.txt ]]; then
  generator=()
elif [[ -z ${CXX:-} ]] && command -v clang++-14 >/dev/null; then
  compiler=(-DCMAKE_CXX_COMPILER=clang++-14)
fi
cmake -S . -B "$build" "${generator[@]}" "${compiler[@]}" -DCMAKE_BUILD_TYPE=Release >/dev/null
# ONNX Runtime for Node.js into $build/node (not committed), which the ONNX export's test runs.
# The package carries the linux-x64 CPU runtime; --ignore-scripts skips its postinstall, which
# only downloads CUDA add-ons. Skipped (the test says so) where npm cannot reach its registry.
ort_node=onnxruntime-node@1.30.0
if [[ ! -f $build/node/node_modules/onnxruntime-node/package.json ]]; then
  mkdir -p "$build/node"
  npm install --prefix "$build/node" --ignore-scripts --no-audit --no-fund "$ort_node" >&2 ||
    echo "bootstrap: warning: could not install $ort_node; the ONNX Runtime checks will skip" >&2
fi
cmake --build "$build" -j "$jobs"
# CTest starts the longest tests first when it knows their times; a new build folder does not
# yet, so it gets the committed ones (tests/ctest_costs.txt, scripts/test_costs.sh).
if [[ ! -f $build/Testing/Temporary/CTestCostData.txt ]]; then
  mkdir -p "$build/Testing/Temporary"
  cp tests/ctest_costs.txt "$build/Testing/Temporary/CTestCostData.txt"
fi
