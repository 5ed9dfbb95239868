# The fuzz build (-DLCAGENT_FUZZ=ON): every object compiled for libFuzzer's coverage feedback and
# with AddressSanitizer and UndefinedBehaviorSanitizer; the fuzz targets of tests/fuzz/ link the
# libFuzzer driver. Only clang has libFuzzer (Debian's clang-14 ships libclang_rt.fuzzer):
#   CC=clang CXX=clang++ cmake -S . -B build-fuzz -G Ninja -DLCAGENT_FUZZ=ON -DLCAGENT_BENCH=OFF
#   ninja -C build-fuzz fuzz_targets        (scripts/fuzz.sh does both, then runs them)
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang" OR NOT CMAKE_C_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "LCAGENT_FUZZ needs clang (libFuzzer is clang's): configure a separate build "
                      "directory with CC=clang CXX=clang++ (the C++ compiler is ${CMAKE_CXX_COMPILER_ID})")
endif()
if(LCAGENT_SANITIZE OR LCAGENT_TSAN)
  message(FATAL_ERROR "LCAGENT_FUZZ brings its own sanitizers; leave LCAGENT_SANITIZE and LCAGENT_TSAN off in a fuzz build")
endif()
# fuzzer-no-link: coverage instrumentation without libFuzzer's main (only the fuzz targets link
# it). -fno-sanitize-recover: undefined behaviour stops the run like a crash, so libFuzzer keeps
# the input, instead of a message it does not count.
add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=undefined
                    -fno-omit-frame-pointer)
# Every executable of the build (the seed writer too) needs the sanitizers' runtimes.
add_link_options(-fsanitize=address,undefined)
