# One precompiled <torch/torch.h>, shared by every translation unit that includes libtorch, and
# kept out of those that do not.
#
# Why (measured on a 2-core machine, GCC 12): a TU that includes <torch/torch.h> spends ~7-10 s
# parsing it and ~7 s instantiating the templates it brings, whatever its own code; the
# precompiled header removes the parsing. Forced onto a TU that does not need torch it costs that
# TU the ~7 s of instantiation for nothing (a torch-free TU compiles in ~1 s), and one header per
# target costs ~40 s each to build. So the header is built once (for the first torch layer) and
# reused by the other layers, the CLI and the tests, and each source that does not include torch,
# directly or through the project's own headers, skips it.

# lcagent_includes_torch(FILE OUT): TRUE when FILE includes a torch, ATen or c10 header directly or
# through project headers (#include "..." resolved against FILE's folder, src/ and tests/).
# Memoised per file in global properties; an include cycle reads as torch-free.
function(lcagent_includes_torch file out)
  get_property(known GLOBAL PROPERTY "LCAGENT_TORCH_${file}" SET)
  if(known)
    get_property(value GLOBAL PROPERTY "LCAGENT_TORCH_${file}")
    set(${out} ${value} PARENT_SCOPE)
    return()
  endif()
  set_property(GLOBAL PROPERTY "LCAGENT_TORCH_${file}" FALSE)
  file(STRINGS ${file} lines REGEX "^[ \t]*#[ \t]*include[ \t]*[<\"]")
  get_filename_component(here ${file} DIRECTORY)
  set(result FALSE)
  foreach(line IN LISTS lines)
    if(line MATCHES "[<\"](torch|ATen|c10)/")
      set(result TRUE)
    elseif(line MATCHES "\"([^\"]+)\"")
      set(header ${CMAKE_MATCH_1})
      foreach(base ${here} ${PROJECT_SOURCE_DIR}/src ${PROJECT_SOURCE_DIR}/tests)
        if(EXISTS ${base}/${header})
          lcagent_includes_torch(${base}/${header} sub)
          set(result ${sub})
          break()
        endif()
      endforeach()
    endif()
    if(result)
      break()
    endif()
  endforeach()
  set_property(GLOBAL PROPERTY "LCAGENT_TORCH_${file}" ${result})
  set(${out} ${result} PARENT_SCOPE)
endfunction()

# lcagent_split_torch(SOURCES TORCH_OUT PLAIN_OUT): SOURCES split into those that include torch
# and the rest.
function(lcagent_split_torch srcs torch_out plain_out)
  set(torch_srcs)
  set(plain_srcs)
  foreach(src IN LISTS srcs)
    lcagent_includes_torch(${src} torch)
    if(torch)
      list(APPEND torch_srcs ${src})
    else()
      list(APPEND plain_srcs ${src})
    endif()
  endforeach()
  set(${torch_out} ${torch_srcs} PARENT_SCOPE)
  set(${plain_out} ${plain_srcs} PARENT_SCOPE)
endfunction()

# lcagent_torch_pch(TARGET): the shared header for TARGET's torch sources; the first target named
# builds it. A target without a torch source gets none.
function(lcagent_torch_pch target)
  get_target_property(srcs ${target} SOURCES)
  lcagent_split_torch("${srcs}" torch_srcs plain_srcs)
  foreach(src IN LISTS plain_srcs)
    set_source_files_properties(${src} TARGET_DIRECTORY ${target} PROPERTIES SKIP_PRECOMPILE_HEADERS ON)
  endforeach()
  if(NOT torch_srcs)
    return()
  endif()
  get_property(owner GLOBAL PROPERTY LCAGENT_TORCH_PCH_OWNER)
  if(owner)
    target_precompile_headers(${target} REUSE_FROM ${owner})
  else()
    target_precompile_headers(${target} PRIVATE <torch/torch.h>)
    set_property(GLOBAL PROPERTY LCAGENT_TORCH_PCH_OWNER ${target})
  endif()
endfunction()

# lcagent_executable(NAME SOURCES src... LIBS lib... [INCLUDES dir...]): an executable whose
# torch-free sources are compiled in batches of eight (a unity build: the headers they share,
# CLI11, GoogleTest, nlohmann/json and spdlog, cost 1-5 s per file to parse) and whose torch
# sources are an object library of their own, one file each, with the shared precompiled header
# (in a unity build every batch would take the target's precompiled header, and with it the ~7 s
# of torch's template instantiation). -DLCAGENT_UNITY=OFF compiles every source alone (a quicker
# edit-compile loop for one file).
function(lcagent_executable name)
  cmake_parse_arguments(E "" "" "SOURCES;LIBS;INCLUDES" ${ARGN})
  lcagent_split_torch("${E_SOURCES}" torch_srcs plain_srcs)
  add_executable(${name} ${plain_srcs})
  target_link_libraries(${name} PRIVATE ${E_LIBS})
  target_include_directories(${name} PRIVATE ${E_INCLUDES})
  if(LCAGENT_UNITY)
    set_target_properties(${name} PROPERTIES UNITY_BUILD ON UNITY_BUILD_BATCH_SIZE 8)
  endif()
  if(torch_srcs)
    add_library(${name}_torch OBJECT ${torch_srcs})
    target_link_libraries(${name}_torch PRIVATE ${E_LIBS})
    target_include_directories(${name}_torch PRIVATE ${E_INCLUDES})
    lcagent_torch_pch(${name}_torch)
    target_link_libraries(${name} PRIVATE ${name}_torch)
  endif()
endfunction()
