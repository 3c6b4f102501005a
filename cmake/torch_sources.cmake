# _cohex_file_needs_torch(FILE OUT_VAR): whether FILE includes LibTorch, directly or through
# cohex's own headers. The scan follows `#include "..."` lines that name a file of the source
# tree; a file needs LibTorch when some file it reaches includes <torch/...>, <ATen/...> or
# <c10/...>. The answer only decides how sources are batched (below), never correctness.
# 94 of cohex's 138 sources need no LibTorch at all.

function(_cohex_file_needs_torch file out_var)
  get_property(known GLOBAL PROPERTY "COHEX_TORCH_${file}" SET)
  if(known)
    get_property(value GLOBAL PROPERTY "COHEX_TORCH_${file}")
    set(${out_var} ${value} PARENT_SCOPE)
    return()
  endif()
  # Marked "no" first, so that include cycles end.
  set_property(GLOBAL PROPERTY "COHEX_TORCH_${file}" OFF)
  set(result OFF)
  if(EXISTS ${file})
    file(STRINGS ${file} includes REGEX "^[ \t]*#[ \t]*include[ \t]*[<\"]")
    foreach(line ${includes})
      if(line MATCHES "<(torch|ATen|c10)/")
        set(result ON)
        break()
      endif()
      if(line MATCHES "\"([^\"]+)\"")
        set(header ${CMAKE_SOURCE_DIR}/${CMAKE_MATCH_1})
        if(EXISTS ${header})
          _cohex_file_needs_torch(${header} sub)
          if(sub)
            set(result ON)
            break()
          endif()
        endif()
      endif()
    endforeach()
  endif()
  set_property(GLOBAL PROPERTY "COHEX_TORCH_${file}" ${result})
  set(${out_var} ${result} PARENT_SCOPE)
endfunction()


# cohex_unity_batches(TARGET SOURCES...): compiles the target's sources in unity batches
# (CMake's UNITY_BUILD_MODE GROUP), sources that include LibTorch and sources that do not in
# separate batches, so that a batch without LibTorch never parses it.
#
# Why: parsing <torch/torch.h> costs ~12 s per translation unit on a 2-core build machine, about what loading a precompiled header of it costs (the .gch is 620 MB), so a
# PCH saves little; a batch of four pays it once. Batches stay small so that an edit still
# recompiles little, and so that two cores have work to share.
set(COHEX_TORCH_BATCH 4 CACHE STRING "LibTorch sources per unity batch")
set(COHEX_PLAIN_BATCH 6 CACHE STRING "other sources per unity batch")
function(cohex_unity_batches target)
  set(torch_n 0)
  set(plain_n 0)
  set(plain_units)
  set(any_torch OFF)
  foreach(src ${ARGN})
    get_source_file_property(skip ${src} SKIP_UNITY_BUILD_INCLUSION)
    get_source_file_property(defs ${src} COMPILE_DEFINITIONS)
    _cohex_file_needs_torch(${src} needs)
    if(needs)
      set(any_torch ON)
    endif()
    if(skip OR defs)
      # Compiled on its own (CMake keeps a source with its own definitions out of unity files).
      if(NOT needs)
        list(APPEND plain_units ${src})
      endif()
      continue()
    endif()
    if(needs)
      math(EXPR batch "${torch_n} / ${COHEX_TORCH_BATCH}")
      math(EXPR torch_n "${torch_n} + 1")
      set_source_files_properties(${src} PROPERTIES UNITY_GROUP "torch_${batch}")
    else()
      math(EXPR batch "${plain_n} / ${COHEX_PLAIN_BATCH}")
      math(EXPR plain_n "${plain_n} + 1")
      set_source_files_properties(${src} PROPERTIES UNITY_GROUP "plain_${batch}")
      # The unity file CMake will generate for this group (its name is CMake's own scheme).
      list(APPEND plain_units
           ${CMAKE_CURRENT_BINARY_DIR}/CMakeFiles/${target}.dir/Unity/unity_plain_${batch}_cxx.cxx)
    endif()
  endforeach()
  list(REMOVE_DUPLICATES plain_units)
  set_target_properties(${target} PROPERTIES UNITY_BUILD ON UNITY_BUILD_MODE GROUP
                                             COHEX_PLAIN_UNITS "${plain_units}"
                                             COHEX_TORCH_SOURCES ${any_torch})
endfunction()

# The precompiled torch header, with clang only. Clang's PCH of <torch/torch.h>, built
# with -fpch-instantiate-templates (CMake adds it), halves a LibTorch translation unit: a batch of
# four model sources took 19.1 s without it and 10.1 s with it; building the PCH takes ~11 s, once
# per optimisation level. GCC's .gch of the same header is 620 MB and costs as much to load as
# parsing the header (what the build used before the unity batches), so with GCC there is none.
# Sources without LibTorch never take it: clang still spends ~4 s loading it into a batch that
# does not need it (datagen's: 10.9 s without, 15.0 s with). The fuzz build (COHEX_FUZZ) keeps
# none, so that its instrumented objects are built as they always were.
if(CMAKE_CXX_COMPILER_ID STREQUAL "Clang" AND NOT COHEX_FUZZ)
  set(_cohex_pch_default ON)
else()
  set(_cohex_pch_default OFF)
endif()
option(COHEX_TORCH_PCH "precompile <torch/torch.h> (clang only)" ${_cohex_pch_default})
if(COHEX_TORCH_PCH AND NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
  message(FATAL_ERROR "COHEX_TORCH_PCH needs clang (GCC's torch PCH is slower than none)")
endif()

# One PCH per set of flags that changes predefined macros (clang refuses a PCH built with
# __OPTIMIZE__ in a translation unit without it): cohex_torch_pch for the libraries and the
# binary (the build type's flags), cohex_torch_pch_tests for the test sources
# (COHEX_TEST_CXX_FLAGS). Each owner is an object library with LibTorch's include folders and
# definitions and nothing else, so that every target that reuses it only adds definitions,
# which clang accepts.
function(_cohex_torch_pch_owner name)
  add_library(${name} OBJECT ${CMAKE_SOURCE_DIR}/cmake/pch_anchor.cpp)
  target_link_libraries(${name} PRIVATE ${TORCH_LIBRARIES})
  target_compile_options(${name} PRIVATE ${ARGN})
  target_precompile_headers(${name} PRIVATE <torch/torch.h>)
endfunction()
if(COHEX_TORCH_PCH)
  _cohex_torch_pch_owner(cohex_torch_pch)
  _cohex_torch_pch_owner(cohex_torch_pch_tests ${COHEX_TEST_CXX_FLAGS})
endif()

# cohex_torch_pch(TARGET OWNER): TARGET's LibTorch sources use OWNER's precompiled header; its
# other sources (as cohex_unity_batches classified them) do not. Nothing without
# COHEX_TORCH_PCH or without a LibTorch source.
function(cohex_torch_pch target owner)
  get_target_property(any_torch ${target} COHEX_TORCH_SOURCES)
  if(NOT COHEX_TORCH_PCH OR NOT any_torch)
    return()
  endif()
  target_precompile_headers(${target} REUSE_FROM ${owner})
  # With position-independent code on (the Python module links the libraries into a shared
  # object), the owner's PCH is built with -fPIC, and clang refuses it in an executable's -fPIE
  # sources: such a target is compiled with -fPIC too (which a PIE links as well).
  get_target_property(type ${target} TYPE)
  if(CMAKE_POSITION_INDEPENDENT_CODE AND type STREQUAL "EXECUTABLE")
    set_target_properties(${target} PROPERTIES POSITION_INDEPENDENT_CODE OFF)
    target_compile_options(${target} PRIVATE -fPIC)
  endif()
  get_target_property(plain ${target} COHEX_PLAIN_UNITS)
  if(plain)
    set_source_files_properties(${plain} PROPERTIES SKIP_PRECOMPILE_HEADERS ON)
  endif()
endfunction()
