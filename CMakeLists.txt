cmake_minimum_required(VERSION 3.25)
project(lcagent VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE RelWithDebInfo)
endif()
set(CMAKE_CXX_FLAGS_RELWITHDEBINFO "-O2 -g1 -DNDEBUG")

option(LCAGENT_SANITIZE "Build with address and undefined-behaviour sanitizers" OFF)
option(LCAGENT_TSAN "Build with ThreadSanitizer (scripts/sanitize.sh --thread runs the threaded tests)" OFF)
option(LCAGENT_BENCH "Build Google Benchmark micro-benchmarks" ON)
option(LCAGENT_MPI "Build MPI actor support" ON)
option(LCAGENT_UNITY "Compile the CLI's and the tests' torch-free sources in batches (cmake/torch_pch.cmake)" ON)
option(LCAGENT_FUZZ "Build the libFuzzer targets of tests/fuzz/ (clang only; scripts/fuzz.sh runs them)" OFF)
option(LCAGENT_PYTHON "Build the Python module (pybind11; python/README.md)" ON)
# The sanitizer and fuzz builds test the C++ code; a Python interpreter would need their runtimes preloaded.
if(LCAGENT_SANITIZE OR LCAGENT_TSAN OR LCAGENT_FUZZ)
  set(LCAGENT_PYTHON OFF)
endif()
# The Python module is a shared object holding every layer: their static libraries are built as
# position-independent code then (the binary's speed is unchanged: docs/python.md, "Speed").
if(LCAGENT_PYTHON)
  set(CMAKE_POSITION_INDEPENDENT_CODE ON)
endif()

# ccache, set up so that another clone of the tree (CI's, a second worktree) hits the same cache:
# paths under the source tree hashed relative to it, the working directory left out (debug info
# may then name the other tree), and precompiled headers accepted. The absolute paths the code
# needs (assets, fixtures, the binary) are compiled into the few files that use them only.
find_program(CCACHE ccache)
if(CCACHE)
  set(CMAKE_CXX_COMPILER_LAUNCHER ${CMAKE_COMMAND} -E env CCACHE_BASEDIR=${CMAKE_SOURCE_DIR}
      CCACHE_NOHASHDIR=1 CCACHE_SLOPPINESS=pch_defines,time_macros,include_file_mtime,include_file_ctime
      ${CCACHE})
endif()
if(LCAGENT_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
endif()
if(LCAGENT_TSAN)
  if(LCAGENT_SANITIZE)
    message(FATAL_ERROR "LCAGENT_TSAN and LCAGENT_SANITIZE cannot be combined (ThreadSanitizer excludes ASan)")
  endif()
  add_compile_options(-fsanitize=thread -fno-omit-frame-pointer)
  add_link_options(-fsanitize=thread)
endif()
# The fuzz build: every target instrumented for libFuzzer, ASan and UBSan (cmake/fuzz.cmake).
if(LCAGENT_FUZZ)
  include(${CMAKE_CURRENT_SOURCE_DIR}/cmake/fuzz.cmake)
endif()
add_compile_options(-Wall -Wextra -Wno-unused-parameter)

find_package(PkgConfig REQUIRED)
find_package(mujoco REQUIRED)
find_package(CLI11 REQUIRED)
find_package(nlohmann_json REQUIRED)
find_package(tomlplusplus REQUIRED)
find_package(fmt REQUIRED)
find_package(spdlog REQUIRED)
find_package(GTest REQUIRED)
find_package(Threads REQUIRED)
find_package(Torch REQUIRED)
find_package(HDF5 REQUIRED COMPONENTS C)
# OpenMPI: the actor ranks of `mpirun ... lcagent train` (agent/mpi_collector.h).
find_package(MPI REQUIRED COMPONENTS C)
# OpenSSL's libcrypto: SHA-256 of user-supplied model files (io/sha256.h).
find_package(OpenSSL REQUIRED)
pkg_check_modules(EGL REQUIRED IMPORTED_TARGET egl)
pkg_check_modules(GL REQUIRED IMPORTED_TARGET gl)
pkg_check_modules(FFMPEG REQUIRED IMPORTED_TARGET libavcodec libavformat libavutil libswscale)
pkg_check_modules(SENTENCEPIECE REQUIRED IMPORTED_TARGET sentencepiece)
pkg_check_modules(STB REQUIRED IMPORTED_TARGET stb)
# cpp-httplib (Debian builds it as a shared library with OpenSSL, zlib and brotli support).
pkg_check_modules(HTTPLIB REQUIRED IMPORTED_TARGET cpp-httplib)

enable_testing()
include(GoogleTest)
include(GNUInstallDirs)

# Where the runtime finds its assets (MJCF scene, prompt templates) when LCAGENT_ASSETS is unset.
set(LCAGENT_ASSET_DIR "${CMAKE_CURRENT_SOURCE_DIR}/assets")
set(LCAGENT_FIXTURE_DIR "${CMAKE_CURRENT_SOURCE_DIR}/tests/fixtures")

include(${CMAKE_CURRENT_SOURCE_DIR}/cmake/torch_pch.cmake)

# lcagent_layer(NAME [TORCH] DEPS ...): one static library per folder of src/, globbing its sources.
# A layer links only to the layers it names, so an include from a higher layer fails to build.
function(lcagent_layer name)
  cmake_parse_arguments(L "TORCH" "" "DEPS" ${ARGN})
  file(GLOB srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/${name}/*.cc)
  if(NOT srcs)
    return()
  endif()
  set_property(GLOBAL APPEND PROPERTY LCAGENT_LAYERS lcagent_${name})
  add_library(lcagent_${name} STATIC ${srcs})
  # lcagent::${name} in an installed tree (find_package(lcagent)), its headers under include/lcagent.
  set_target_properties(lcagent_${name} PROPERTIES EXPORT_NAME ${name})
  target_include_directories(lcagent_${name} PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/src>
                                                    $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}/lcagent>)
  target_link_libraries(lcagent_${name} PUBLIC ${L_DEPS})
  if(L_TORCH)
    target_link_libraries(lcagent_${name} PUBLIC torch)
    lcagent_torch_pch(lcagent_${name})
  endif()
endfunction()

# How the tests are registered with CTest. By default each GoogleTest binary is a few CTest
# entries (every libtorch-linked process pays libtorch's start-up, so one process per case made
# the suite several times slower): one entry for its fast cases and LCAGENT_TEST_SHARDS shards
# (GTEST_TOTAL_SHARDS / GTEST_SHARD_INDEX) for the cases listed as slow in tests/slow_tests.cmake.
# Labels: `ctest -L fast` is the edit-test loop, `ctest -L slow` the rest; `ctest` runs both.
option(LCAGENT_TEST_PER_CASE "Register every GoogleTest case as its own CTest test (gtest_discover_tests)" OFF)
set(LCAGENT_TEST_SHARDS 2 CACHE STRING "Shards per test binary for its slow cases (tests/slow_tests.cmake may set more)")
include(${CMAKE_CURRENT_SOURCE_DIR}/tests/slow_tests.cmake)

# lcagent_tests(LAYER): one GoogleTest binary per tests/ folder, linked against that layer.
function(lcagent_tests name)
  file(GLOB srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/tests/${name}/*.cc)
  if(NOT srcs OR NOT TARGET lcagent)
    return()
  endif()
  lcagent_executable(test_${name} SOURCES ${srcs} LIBS ${ARGN} GTest::gtest GTest::gtest_main GTest::gmock
                     INCLUDES ${CMAKE_CURRENT_SOURCE_DIR}/tests)
  foreach(src ${srcs})
    file(STRINGS ${src} runs_binary REGEX "LCAGENT_BINARY|run_lcagent[.]h")
    if(runs_binary)
      # A test that runs the binary needs it built first; the others do not wait for it (the
      # sanitizer CI step builds the torch-free layers' tests only).
      add_dependencies(test_${name} lcagent)
    endif()
    file(STRINGS ${src} uses REGEX "LCAGENT_(ASSET_DIR|FIXTURE_DIR|BINARY)|run_lcagent[.]h")
    if(uses)
      set_source_files_properties(${src} TARGET_DIRECTORY test_${name} PROPERTIES COMPILE_DEFINITIONS
          "LCAGENT_ASSET_DIR=\"${LCAGENT_ASSET_DIR}\";LCAGENT_FIXTURE_DIR=\"${LCAGENT_FIXTURE_DIR}\";LCAGENT_BINARY=\"$<TARGET_FILE:lcagent>\"")
    endif()
  endforeach()
  # Every test process starts through tests/test_env.sh, the one place its environment is set.
  set(run_in_env ${CMAKE_CURRENT_SOURCE_DIR}/tests/test_env.sh)
  # The slow cases of this binary as a GoogleTest filter ("A.*:B.c"), from tests/slow_tests.cmake.
  list(JOIN LCAGENT_SLOW_TESTS_${name} ":" slow)
  if(LCAGENT_TEST_PER_CASE)
    set_target_properties(test_${name} PROPERTIES CROSSCOMPILING_EMULATOR ${run_in_env})
    if(slow)
      gtest_discover_tests(test_${name} DISCOVERY_TIMEOUT 60 TEST_FILTER "-${slow}" PROPERTIES LABELS fast)
      gtest_discover_tests(test_${name} DISCOVERY_TIMEOUT 60 TEST_FILTER "${slow}" PROPERTIES LABELS slow)
    else()
      gtest_discover_tests(test_${name} DISCOVERY_TIMEOUT 60 PROPERTIES LABELS fast)
    endif()
    return()
  endif()
  if(NOT slow STREQUAL "*")
    add_test(NAME ${name}.fast COMMAND ${run_in_env} $<TARGET_FILE:test_${name}> --gtest_filter=-${slow})
    set_tests_properties(${name}.fast PROPERTIES LABELS fast)
  endif()
  if(slow)
    set(shards ${LCAGENT_TEST_SHARDS})
    if(DEFINED LCAGENT_SLOW_SHARDS_${name})
      set(shards ${LCAGENT_SLOW_SHARDS_${name}})
    endif()
    math(EXPR last "${shards} - 1")
    foreach(i RANGE ${last})
      set(t ${name}.slow.${i})
      add_test(NAME ${t} COMMAND ${run_in_env} $<TARGET_FILE:test_${name}> --gtest_filter=${slow})
      # COST: ctest -j starts the costliest entries first (a fresh build has no timings of its own
      # yet), so a long shard does not start last and leave a core idle at the end.
      set(cost 5)
      if(DEFINED LCAGENT_SLOW_COST_${name})
        set(cost ${LCAGENT_SLOW_COST_${name}})
      endif()
      set_tests_properties(${t} PROPERTIES LABELS slow COST ${cost}
          ENVIRONMENT "GTEST_TOTAL_SHARDS=${shards};GTEST_SHARD_INDEX=${i}")
    endforeach()
  endif()
endfunction()

set_source_files_properties(src/core/assets.cc PROPERTIES
    COMPILE_DEFINITIONS "LCAGENT_ASSET_DIR=\"${LCAGENT_ASSET_DIR}\";LCAGENT_SCRIPT_DIR=\"${CMAKE_CURRENT_SOURCE_DIR}/scripts\"")
lcagent_layer(core DEPS tomlplusplus::tomlplusplus nlohmann_json::nlohmann_json fmt::fmt)
lcagent_layer(env DEPS lcagent_core mujoco::mujoco PkgConfig::EGL PkgConfig::GL Threads::Threads)
lcagent_layer(io DEPS lcagent_core PkgConfig::FFMPEG PkgConfig::STB HDF5::HDF5 OpenSSL::Crypto z)
# spdlog for the diagnostics a layer cannot throw (a destructor's failed final write); PRIVATE keeps
# its compile definitions out of the layers above. The CLI configures the sinks (cli/logging.h).
target_link_libraries(lcagent_io PRIVATE spdlog::spdlog)
# nn: torch helpers shared by the model layers (safetensors <-> tensors, checked state-dict loading).
lcagent_layer(nn TORCH DEPS lcagent_io)
lcagent_layer(vlm TORCH DEPS lcagent_env lcagent_nn)
# planner: SentencePiece is NOT linked into the layer: Debian's libsentencepiece exports a bundled
# protobuf-lite that clashes with libtorch's libprotobuf (crash before main). A small shim library
# links it and the tokenizer dlopens the shim privately (src/planner/sentencepiece_shim/).
add_library(lcagent_sentencepiece SHARED src/planner/sentencepiece_shim/sentencepiece_shim.cc)
target_link_libraries(lcagent_sentencepiece PRIVATE PkgConfig::SENTENCEPIECE)
set_target_properties(lcagent_sentencepiece PROPERTIES CXX_VISIBILITY_PRESET hidden)
lcagent_layer(planner TORCH DEPS lcagent_nn PkgConfig::HTTPLIB ${CMAKE_DL_LIBS})
add_dependencies(lcagent_planner lcagent_sentencepiece)
set_source_files_properties(src/planner/sentencepiece_tokenizer.cc TARGET_DIRECTORY lcagent_planner PROPERTIES
    COMPILE_DEFINITIONS LCAGENT_SENTENCEPIECE_SHIM="$<TARGET_FILE:lcagent_sentencepiece>")
lcagent_layer(policy TORCH DEPS lcagent_core lcagent_nn)
# store: the lifelong store (HDF5 shards in robomimic's layout); plain data, no torch, no MuJoCo.
lcagent_layer(store DEPS lcagent_core lcagent_io)
# The actors' batch-1 forward (policy_kernel.h) is measurably faster at -O3 (README, "The agent").
set_source_files_properties(src/policy/policy_kernel.cc TARGET_DIRECTORY lcagent_policy PROPERTIES COMPILE_OPTIONS "-O3")
get_property(lower_layers GLOBAL PROPERTY LCAGENT_LAYERS)
lcagent_layer(agent TORCH DEPS ${lower_layers})
target_link_libraries(lcagent_agent PUBLIC MPI::MPI_C)
# Only the C API is used: keep OpenMPI's deprecated C++ bindings (MPI::Comm ...) out of mpi.h.
target_compile_definitions(lcagent_agent PRIVATE OMPI_SKIP_MPICXX=1 MPICH_SKIP_MPICXX=1)
# skills: what is built on trained runs: skill runs, the scheduler, demonstrations and imitation.
lcagent_layer(skills TORCH DEPS lcagent_agent)
# reproduce: the paper's experiments as jobs of the lcagent binary (no torch, no MuJoCo: it runs them).
lcagent_layer(reproduce DEPS lcagent_core)
get_property(all_layers GLOBAL PROPERTY LCAGENT_LAYERS)

file(GLOB cli_srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/cli/*.cc)
lcagent_executable(lcagent SOURCES ${cli_srcs} LIBS ${all_layers} CLI11::CLI11 spdlog::spdlog)
# The source tree's commit, compiled into the binary (a copy pinned by `lcagent reproduce` keeps it).
add_custom_target(lcagent_revision
    COMMAND ${CMAKE_COMMAND} -DSRC=${CMAKE_CURRENT_SOURCE_DIR} -DOUT=${CMAKE_BINARY_DIR}/generated/lcagent_revision.h
            -P ${CMAKE_CURRENT_SOURCE_DIR}/cmake/revision.cmake
    BYPRODUCTS ${CMAKE_BINARY_DIR}/generated/lcagent_revision.h VERBATIM)
add_dependencies(lcagent lcagent_revision)
set_source_files_properties(src/cli/revision.cc TARGET_DIRECTORY lcagent PROPERTIES
    SKIP_UNITY_BUILD_INCLUSION ON INCLUDE_DIRECTORIES ${CMAKE_BINARY_DIR}/generated)

lcagent_tests(core lcagent_core)
lcagent_tests(env lcagent_env lcagent_io)
lcagent_tests(io lcagent_io)
lcagent_tests(store lcagent_store)
lcagent_tests(reproduce lcagent_reproduce)
# The store command's test builds its store with the library.
lcagent_tests(cli lcagent_core lcagent_io lcagent_store nlohmann_json::nlohmann_json)
foreach(layer nn vlm planner policy agent skills)
  if(TARGET lcagent_${layer})
    lcagent_tests(${layer} lcagent_${layer})
  endif()
endforeach()

# The Python module: build/python/lcagent/ holds the package (python/lcagent/*.py) and its C++ half
# _lcagent (python/module.cc), so PYTHONPATH=build/python imports it from the build tree.
if(LCAGENT_PYTHON)
  # Debian's interpreter, whose numpy the tests use (a python3 earlier on PATH may have neither).
  if(NOT DEFINED PYTHON_EXECUTABLE AND EXISTS /usr/bin/python3)
    set(PYTHON_EXECUTABLE /usr/bin/python3 CACHE FILEPATH "The Python the module is built for")
  endif()
  find_package(pybind11 CONFIG REQUIRED)
  pybind11_add_module(lcagent_python MODULE NO_EXTRAS ${CMAKE_CURRENT_SOURCE_DIR}/python/module.cc)
  target_link_libraries(lcagent_python PRIVATE ${all_layers})
  set(python_dir ${CMAKE_BINARY_DIR}/python/lcagent)
  set_target_properties(lcagent_python PROPERTIES OUTPUT_NAME _lcagent LIBRARY_OUTPUT_DIRECTORY ${python_dir})
  # The package's Python files, copied whenever one changes.
  file(GLOB python_srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/python/lcagent/*.py)
  set(python_copies)
  foreach(src ${python_srcs})
    get_filename_component(name ${src} NAME)
    add_custom_command(OUTPUT ${python_dir}/${name} COMMAND ${CMAKE_COMMAND} -E copy ${src} ${python_dir}/${name}
                       DEPENDS ${src})
    list(APPEND python_copies ${python_dir}/${name})
  endforeach()
  add_custom_target(lcagent_python_files ALL DEPENDS ${python_copies})
  add_dependencies(lcagent_python lcagent_python_files)
  set(LCAGENT_PYTHON_INSTALL_DIR ${CMAKE_INSTALL_LIBDIR}/python${PYTHON_VERSION_MAJOR}.${PYTHON_VERSION_MINOR}/dist-packages
      CACHE STRING "Where cmake --install puts the Python package (relative to the prefix: Debian's site directory)")
  install(TARGETS lcagent_python LIBRARY DESTINATION ${LCAGENT_PYTHON_INSTALL_DIR}/lcagent)
  install(FILES ${python_srcs} DESTINATION ${LCAGENT_PYTHON_INSTALL_DIR}/lcagent)
  # The package's tests (pytest), against the build tree's module.
  add_test(NAME python COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/tests/test_env.sh ${PYTHON_EXECUTABLE} -m pytest -q
                               -p no:cacheprovider ${CMAKE_CURRENT_SOURCE_DIR}/python/tests)
  set_tests_properties(python PROPERTIES LABELS slow COST 20 ENVIRONMENT "PYTHONPATH=${CMAKE_BINARY_DIR}/python;LCAGENT_BINARY=$<TARGET_FILE:lcagent>")
endif()

# The report pages end to end (lcagent report, lcagent reproduce), checked in headless Chromium.
if(EXISTS /usr/bin/python3)
  add_test(NAME report COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/tests/test_env.sh /usr/bin/python3 -m pytest -q
                               -p no:cacheprovider ${CMAKE_CURRENT_SOURCE_DIR}/tests/report)
  set_tests_properties(report PROPERTIES LABELS slow COST 25 ENVIRONMENT "LCAGENT_BINARY=$<TARGET_FILE:lcagent>")
endif()

# The README's and the manual's relative links and anchors resolve (results pages are rewritten
# by `lcagent report --docs`, and a heading renamed there breaks the links into it).
if(EXISTS /usr/bin/python3)
  add_test(NAME docs.links COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/scripts/check_links.py
                                   ${CMAKE_CURRENT_SOURCE_DIR})
  set_tests_properties(docs.links PROPERTIES LABELS fast)
endif()

# `cmake --install build [--prefix P]`: the binary, the SentencePiece shim, the assets, the Python
# package (above), and the layers as a CMake package: find_package(lcagent) gives lcagent::core,
# lcagent::env, ... (tests/install/ builds a consumer against an installed tree). An installed
# binary or module finds the assets and the shim beside it (core/assets.h, InstalledPath).
install(TARGETS lcagent RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(TARGETS lcagent_sentencepiece LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}/lcagent)
install(DIRECTORY assets/ DESTINATION ${CMAKE_INSTALL_DATADIR}/lcagent/assets)
# The report writer and what it imports (`lcagent report`, `lcagent reproduce`; ScriptDir()).
install(FILES scripts/report.py scripts/runs.py scripts/plot_run.py scripts/plot_vlm_study.py scripts/check_html.py scripts/keep_results.py DESTINATION ${CMAKE_INSTALL_DATADIR}/lcagent/scripts)
install(TARGETS ${all_layers} EXPORT lcagentTargets ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}/lcagent)
install(DIRECTORY src/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/lcagent FILES_MATCHING PATTERN "*.h"
        PATTERN "cli" EXCLUDE PATTERN "sentencepiece_shim" EXCLUDE)
install(EXPORT lcagentTargets NAMESPACE lcagent:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/lcagent)
include(CMakePackageConfigHelpers)
configure_package_config_file(cmake/lcagentConfig.cmake.in ${CMAKE_BINARY_DIR}/lcagentConfig.cmake
                              INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/lcagent)
write_basic_package_version_file(${CMAKE_BINARY_DIR}/lcagentConfigVersion.cmake COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_BINARY_DIR}/lcagentConfig.cmake ${CMAKE_BINARY_DIR}/lcagentConfigVersion.cmake
        DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/lcagent)
if(LCAGENT_PYTHON)
  add_test(NAME install COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/tests/test_env.sh
                                ${CMAKE_CURRENT_SOURCE_DIR}/tests/install/check_install.sh ${CMAKE_BINARY_DIR}
                                ${PYTHON_EXECUTABLE} ${LCAGENT_PYTHON_INSTALL_DIR})
  set_tests_properties(install PROPERTIES LABELS slow COST 30)
endif()

# The fuzz targets, one per reader of outside input (tests/fuzz/README.md): `ninja fuzz_targets`.
if(LCAGENT_FUZZ)
  add_subdirectory(tests/fuzz)
endif()

if(LCAGENT_BENCH)
  find_package(benchmark REQUIRED)
  file(GLOB bench_srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/bench/*.cc)
  if(bench_srcs)
    add_executable(lcagent_microbench ${bench_srcs})
    target_link_libraries(lcagent_microbench PRIVATE lcagent_env benchmark::benchmark_main)
  endif()
endif()
