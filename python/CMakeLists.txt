# The Python module: cohex._cohex (pybind11) over the same libraries as the cohex binary, and
# the package python/cohex around it. The build lays the package out in build/python, so that
# PYTHONPATH=build/python /usr/bin/python3 -c "import cohex" works without installing.
file(GLOB cohex_python_srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
pybind11_add_module(cohex_python MODULE ${cohex_python_srcs})
target_link_libraries(cohex_python PRIVATE cohex_explain cohex_pipeline cohex_train cohex_eval
                      cohex_generator cohex_model)
target_compile_options(cohex_python PRIVATE -Wall -Wextra)
# One translation unit per batch, as the libraries: pybind11's and LibTorch's headers parsed once.
cohex_unity_batches(cohex_python ${cohex_python_srcs})
# The libraries' precompiled LibTorch header for its LibTorch batch (17 s -> 8 s), which clang
# takes only under the same -fvisibility: so the module's own sources keep the default instead
# of pybind11_add_module's hidden. pybind11's namespace is hidden by its own attribute, and the
# static libraries linked in are compiled with the default anyway.
set_target_properties(cohex_python PROPERTIES CXX_VISIBILITY_PRESET default)
cohex_torch_pch(cohex_python cohex_torch_pch)
target_compile_definitions(cohex_python PRIVATE COHEX_VERSION="${PROJECT_VERSION}")
set_target_properties(cohex_python PROPERTIES OUTPUT_NAME _cohex
                      LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/python/cohex)

# The package's Python files beside the extension in build/python/cohex (copied at every build,
# so an edit shows without re-running CMake).
file(GLOB cohex_python_package CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/cohex/*.py
     ${CMAKE_CURRENT_SOURCE_DIR}/cohex/*.pyi ${CMAKE_CURRENT_SOURCE_DIR}/cohex/py.typed)
add_custom_command(TARGET cohex_python POST_BUILD
                   COMMAND ${CMAKE_COMMAND} -E copy_if_different ${cohex_python_package}
                           ${CMAKE_BINARY_DIR}/python/cohex/
                   COMMENT "Copying the Python package into build/python/cohex")

# `cmake --install`: the package into PREFIX/lib/python3/dist-packages/cohex, Debian's
# layout, which /usr/bin/python3 reads for the prefix /usr (the .deb python3-cohex, CMake component python);
# for another prefix, PYTHONPATH=PREFIX/lib/python3/dist-packages (docs/python.md).
set(COHEX_PYTHON_INSTALL_DIR lib/python3/dist-packages
    CACHE STRING "where cmake --install puts the package cohex, relative to the prefix")
install(TARGETS cohex_python LIBRARY DESTINATION ${COHEX_PYTHON_INSTALL_DIR}/cohex
        COMPONENT python)
install(FILES ${cohex_python_package} DESTINATION ${COHEX_PYTHON_INSTALL_DIR}/cohex
        COMPONENT python)

# The pytest suite (python/tests), one CTest test per file, labelled python and integration: it
# compares the module with the cohex binary, so both are built first (they are in ALL).
file(GLOB cohex_python_tests CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/tests/test_*.py)
foreach(t ${cohex_python_tests})
  get_filename_component(stem ${t} NAME_WE)
  add_test(NAME Python.${stem}
           COMMAND ${Python3_EXECUTABLE} -m pytest -q -p no:cacheprovider ${t}
           WORKING_DIRECTORY ${CMAKE_SOURCE_DIR})
  set_tests_properties(Python.${stem} PROPERTIES LABELS "python;integration" TIMEOUT 300
                       ENVIRONMENT
                       "PYTHONPATH=${CMAKE_BINARY_DIR}/python;COHEX_BINARY=$<TARGET_FILE:cohex>;PYTHONDONTWRITEBYTECODE=1")
endforeach()
