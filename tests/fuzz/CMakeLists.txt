# The fuzz targets (-DLCAGENT_FUZZ=ON, cmake/fuzz.cmake): one libFuzzer executable per reader of
# outside input, `fuzz_<name>` from <name>_fuzz.cc; `ninja fuzz_targets` builds them all and the
# seed writer. scripts/fuzz.sh builds and runs them; README.md lists what each drives.
#
# Each target links only the torch-free layers it needs (core, io, store, env). A reader that lives
# in a torch layer but whose .cc is itself torch-free is compiled into the target from src/
# (SOURCES); the two readers that are torch code (the checked state-dict load, the VLM dataset)
# link libtorch (TORCH).

add_custom_target(fuzz_targets)

# lcagent_fuzz_target(NAME [TORCH] [SOURCES src/...] [LIBS lib...])
function(lcagent_fuzz_target name)
  cmake_parse_arguments(F "TORCH" "" "SOURCES;LIBS" ${ARGN})
  set(srcs ${CMAKE_CURRENT_SOURCE_DIR}/${name}_fuzz.cc)
  foreach(src ${F_SOURCES})
    list(APPEND srcs ${PROJECT_SOURCE_DIR}/${src})
  endforeach()
  add_executable(fuzz_${name} ${srcs})
  target_include_directories(fuzz_${name} PRIVATE ${PROJECT_SOURCE_DIR}/src ${CMAKE_CURRENT_SOURCE_DIR})
  target_link_libraries(fuzz_${name} PRIVATE ${F_LIBS})
  target_link_options(fuzz_${name} PRIVATE -fsanitize=fuzzer)
  if(F_TORCH)
    target_link_libraries(fuzz_${name} PRIVATE torch)
    lcagent_torch_pch(fuzz_${name})
  endif()
  add_dependencies(fuzz_targets fuzz_${name})
endfunction()

# Weights and tensor files.
lcagent_fuzz_target(safetensors LIBS lcagent_io)
lcagent_fuzz_target(state_dict TORCH LIBS lcagent_nn)
# Instructions and planner output.
lcagent_fuzz_target(task_text SOURCES src/planner/template_planner.cc src/planner/planner.cc src/planner/plan_parser.cc
                    LIBS lcagent_core)
lcagent_fuzz_target(plan_parser SOURCES src/planner/plan_parser.cc LIBS lcagent_core)
lcagent_fuzz_target(http_reply
                    SOURCES src/planner/http_planner.cc src/planner/prompt.cc src/planner/planner.cc
                            src/planner/plan_parser.cc
                    LIBS lcagent_core PkgConfig::HTTPLIB)
lcagent_fuzz_target(plan_cache SOURCES src/planner/plan_cache.cc src/planner/planner.cc LIBS lcagent_core)
# Configs read from files.
lcagent_fuzz_target(config_json
                    SOURCES src/agent/agent_config.cc src/agent/subgoal_rewards.cc src/policy/policy_config.cc
                            src/skills/skills_config.cc src/vlm/clip_config.cc
                    LIBS lcagent_env)
lcagent_fuzz_target(config_toml SOURCES src/planner/planner_config.cc LIBS lcagent_core)
lcagent_fuzz_target(command_config SOURCES src/cli/config_file.cc LIBS lcagent_core CLI11::CLI11)
# What --resume reads back.
lcagent_fuzz_target(metrics_csv SOURCES src/agent/round_metrics.cc LIBS lcagent_core)
lcagent_fuzz_target(checkpoint SOURCES src/agent/checkpoint_state.cc LIBS lcagent_core)
# MPI messages.
lcagent_fuzz_target(episode_message SOURCES src/agent/episode.cc LIBS lcagent_core)
lcagent_fuzz_target(mpi_request SOURCES src/agent/mpi_messages.cc LIBS lcagent_core)
# Data: the VLM's dataset, the lifelong store, demonstration videos.
lcagent_fuzz_target(vlm_dataset TORCH SOURCES src/vlm/vlm_dataset.cc LIBS lcagent_io)
lcagent_fuzz_target(store_shard LIBS lcagent_store)
lcagent_fuzz_target(store_sidecar LIBS lcagent_store)
lcagent_fuzz_target(store_meta LIBS lcagent_store)
lcagent_fuzz_target(video LIBS lcagent_io PkgConfig::FFMPEG)

# The seed corpora's writer (tests/fuzz/make_corpus.sh): small valid files made by the project's
# own writers, and malformed variants of them.
set(seed_srcs seed_writer.cc)
foreach(src src/vlm/vlm_dataset.cc src/agent/episode.cc src/agent/mpi_messages.cc src/agent/agent_config.cc src/agent/subgoal_rewards.cc
            src/agent/round_metrics.cc src/policy/policy_config.cc src/skills/skills_config.cc src/vlm/clip_config.cc
            src/planner/plan_cache.cc src/planner/planner.cc)
  list(APPEND seed_srcs ${PROJECT_SOURCE_DIR}/${src})
endforeach()
add_executable(fuzz_seed_writer ${seed_srcs})
target_include_directories(fuzz_seed_writer PRIVATE ${PROJECT_SOURCE_DIR}/src ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_definitions(fuzz_seed_writer PRIVATE LCAGENT_FIXTURE_DIR="${LCAGENT_FIXTURE_DIR}")
target_link_libraries(fuzz_seed_writer PRIVATE lcagent_store lcagent_io lcagent_env torch)
lcagent_torch_pch(fuzz_seed_writer)
add_dependencies(fuzz_targets fuzz_seed_writer)
