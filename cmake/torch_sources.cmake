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
# Why (issue 19): parsing <torch/torch.h> costs ~12 s per translation unit on our 2-core
# machines, about what loading a precompiled header of it costs (the .gch is 620 MB), so a
# PCH saves little; a batch of four pays it once. Batches stay small so that an edit still
# recompiles little, and so that two cores have work to share.
set(COHEX_TORCH_BATCH 4 CACHE STRING "LibTorch sources per unity batch")
set(COHEX_PLAIN_BATCH 6 CACHE STRING "other sources per unity batch")
function(cohex_unity_batches target)
  set(torch_n 0)
  set(plain_n 0)
  foreach(src ${ARGN})
    get_source_file_property(skip ${src} SKIP_UNITY_BUILD_INCLUSION)
    if(skip)
      continue()
    endif()
    _cohex_file_needs_torch(${src} needs)
    if(needs)
      math(EXPR batch "${torch_n} / ${COHEX_TORCH_BATCH}")
      math(EXPR torch_n "${torch_n} + 1")
      set_source_files_properties(${src} PROPERTIES UNITY_GROUP "torch_${batch}")
    else()
      math(EXPR batch "${plain_n} / ${COHEX_PLAIN_BATCH}")
      math(EXPR plain_n "${plain_n} + 1")
      set_source_files_properties(${src} PROPERTIES UNITY_GROUP "plain_${batch}")
    endif()
  endforeach()
  set_target_properties(${target} PROPERTIES UNITY_BUILD ON UNITY_BUILD_MODE GROUP)
endfunction()
