# cohex_skip_pch_without_torch(SOURCES...): marks every source that does not include LibTorch,
# directly or through cohex's own headers, with SKIP_PRECOMPILE_HEADERS.
#
# Why (issue 19): the one precompiled header (<torch/torch.h>, 620 MB as a .gch) is loaded by
# every source of a target that reuses it, and loading it costs about as much as parsing
# torch.h itself: eval/metrics.cpp took 0.5 s without it and 13 s with it, cli/cmd_split.cpp
# 10 s and 25 s (2-core machine, -O3). 94 of cohex's 138 sources need no LibTorch at all.
#
# The scan follows `#include "..."` lines that name a file of the source tree; a source needs
# the header when some file it reaches includes <torch/...>, <ATen/...> or <c10/...>. The
# result only decides speed, never correctness: a source that gains a torch include later
# still compiles (it parses torch itself until CMake re-runs).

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

function(cohex_skip_pch_without_torch)
  foreach(src ${ARGN})
    _cohex_file_needs_torch(${src} needs)
    if(NOT needs)
      set_source_files_properties(${src} PROPERTIES SKIP_PRECOMPILE_HEADERS ON)
    endif()
  endforeach()
endfunction()
