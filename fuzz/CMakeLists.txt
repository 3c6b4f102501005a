# Fuzz targets (README "Fuzzing"): one fuzz/<target>_fuzz.cpp per reader of outside
# data, each defining LLVMFuzzerTestOneInput.
#
# With COHEX_FUZZ (scripts/fuzz.sh, clang, its own build folder) each target is a libFuzzer
# binary fuzz/fuzz_<target>. Otherwise every target is linked into one plain executable,
# fuzz_replay (one LibTorch-sized link instead of one per target), its entry point renamed to
# cohex_fuzz_<target>, and ctest replays fuzz/corpus/<target> and fuzz/regressions/<target>
# with one test per target.

file(GLOB fuzz_srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_fuzz.cpp)
add_library(cohex_fuzz_util STATIC fuzz_util.cpp)
target_link_libraries(cohex_fuzz_util PUBLIC cohex_core)
# The libraries each target reads through (fuzz_replay links them all). Each libFuzzer target
# links only its own, so that the instrumented build of the readers it needs comes first.
set(fuzz_libs_pairs_tsv cohex_core)
set(fuzz_libs_triplets_json cohex_data)
set(fuzz_libs_datagen_config cohex_generator)
set(fuzz_libs_safetensors cohex_model)
set(fuzz_libs_pytorch_bin cohex_model)
set(fuzz_libs_model_config cohex_model)
set(fuzz_libs_predictions_jsonl cohex_eval)
set(fuzz_libs_episode cohex_explain)
set(fuzz_libs_train_config cohex_train)
set(fuzz_libs_pretrain_config cohex_train)
set(fuzz_libs_experiment_config cohex_pipeline)
# The request decoder of `cohex serve` reads through the episode reader only: in the fuzz
# build, its two sources over the rules library (no LibTorch, no HTTP).
set(fuzz_libs_serve_request cohex_fuzz_serve_request)
# The tokenizer targets are built from the tokenizer sources themselves (none includes LibTorch)
# instead of cohex_model: AddressSanitizer refuses the RTLD_DEEPBIND with which cohex loads
# SentencePiece apart from LibTorch's protobuf (model/sentencepiece.cpp), so under it
# SentencePiece is loaded plainly, into a process that must then hold no LibTorch.
foreach(name tokenizer_wordpiece tokenizer_bpe tokenizer_sentencepiece)
  set(fuzz_libs_${name} cohex_fuzz_tokenizers)
endforeach()

set(fuzz_targets)
foreach(src ${fuzz_srcs})
  get_filename_component(name ${src} NAME_WE)
  string(REGEX REPLACE "_fuzz$" "" name ${name})
  list(APPEND fuzz_targets ${name})
endforeach()

if(COHEX_FUZZ)
  set(tokenizer_srcs)
  foreach(src tokenizer tokenizer_common tokenizer_bert tokenizer_roberta tokenizer_deberta_v2
              sentencepiece unicode)
    list(APPEND tokenizer_srcs ${CMAKE_SOURCE_DIR}/model/${src}.cpp)
  endforeach()
  add_library(cohex_fuzz_tokenizers STATIC ${tokenizer_srcs})
  target_link_libraries(cohex_fuzz_tokenizers PUBLIC cohex_core ${CMAKE_DL_LIBS})
  target_compile_definitions(cohex_fuzz_tokenizers PRIVATE COHEX_SPM_NO_DEEPBIND
                             COHEX_SPM_SHIM_PATH="$<TARGET_FILE:cohex_spm>")
  add_dependencies(cohex_fuzz_tokenizers cohex_spm)
  add_library(cohex_fuzz_serve_request STATIC ${CMAKE_SOURCE_DIR}/serve/request.cpp
                                              ${CMAKE_SOURCE_DIR}/explain/episode.cpp)
  target_link_libraries(cohex_fuzz_serve_request PUBLIC cohex_rules)
  foreach(name ${fuzz_targets})
    add_executable(fuzz_${name} ${name}_fuzz.cpp)
    if(NOT DEFINED fuzz_libs_${name})
      message(FATAL_ERROR "fuzz/${name}_fuzz.cpp: list its libraries as fuzz_libs_${name}")
    endif()
    target_link_libraries(fuzz_${name} PRIVATE cohex_fuzz_util ${fuzz_libs_${name}})
    target_link_options(fuzz_${name} PRIVATE -fsanitize=fuzzer)
    set_target_properties(fuzz_${name} PROPERTIES RUNTIME_OUTPUT_DIRECTORY
                                                  ${CMAKE_BINARY_DIR}/fuzz)
  endforeach()
else()
  set(table "")
  foreach(name ${fuzz_targets})
    string(APPEND table "COHEX_FUZZ_TARGET(${name})\n")
    set_source_files_properties(${name}_fuzz.cpp PROPERTIES COMPILE_DEFINITIONS
                                LLVMFuzzerTestOneInput=cohex_fuzz_${name})
  endforeach()
  file(CONFIGURE OUTPUT ${CMAKE_CURRENT_BINARY_DIR}/fuzz_targets.inc CONTENT "${table}")
  add_executable(fuzz_replay replay_main.cpp seed_writer.cpp ${fuzz_srcs})
  target_link_libraries(fuzz_replay PRIVATE cohex_fuzz_util cohex_explain cohex_pipeline
                        cohex_serve cohex_test_zygote)
  # Through the test fork server, as the GoogleTest executables (tests/test_zygote.h).
  set(replay_runner)
  if(COHEX_TEST_ZYGOTE)
    set(replay_runner ${CMAKE_BINARY_DIR}/cohex_test_run)
    add_dependencies(fuzz_replay cohex_test_run)
  endif()
  target_include_directories(fuzz_replay PRIVATE ${CMAKE_CURRENT_BINARY_DIR})
  target_compile_options(fuzz_replay PRIVATE -Wall -Wextra ${COHEX_TEST_CXX_FLAGS})
  # The targets, each with its own definition, compile on their own; the batches sort out which
  # sources take the precompiled torch header.
  cohex_unity_batches(fuzz_replay ${CMAKE_CURRENT_SOURCE_DIR}/replay_main.cpp
                      ${CMAKE_CURRENT_SOURCE_DIR}/seed_writer.cpp ${fuzz_srcs})
  cohex_torch_pch(fuzz_replay cohex_torch_pch_tests)
  foreach(name ${fuzz_targets})
    add_test(NAME fuzz_replay.${name}
             COMMAND ${replay_runner} $<TARGET_FILE:fuzz_replay> ${name}
                     ${CMAKE_CURRENT_SOURCE_DIR}/corpus/${name}
                     ${CMAKE_CURRENT_SOURCE_DIR}/regressions/${name})
    set_tests_properties(fuzz_replay.${name} PROPERTIES LABELS unit)
  endforeach()
endif()
