// Shared by the fuzz targets: what counts as a clean refusal, and scratch files for the readers
// that take a path.
//
// A reader given hostile bytes may return or throw lcagent::Error (the project's one error type:
// the expected outcome of bad input). Anything else is a finding and is left to escape: another
// exception type (libFuzzer reports it as an uncaught exception and keeps the input), a crash,
// undefined behaviour, a leak, or an allocation above -malloc_limit_mb.
#pragma once

#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>
#include <system_error>

#include "core/error.h"

namespace lcagent::fuzz {

// Runs `read`; an lcagent::Error is a clean refusal. Returns 0, libFuzzer's "keep going".
template <class Read>
int Refusing(Read&& read) {
  try {
    read();
  } catch (const Error&) {
  }
  return 0;
}

// The input as text.
inline std::string Text(const uint8_t* data, size_t size) { return std::string(reinterpret_cast<const char*>(data), size); }

// Stops the run with a message when an invariant of a reader's result fails (a wrong result is a
// finding too, not only a crash).
inline void Check(bool ok, const char* what) {
  if (!ok) {
    std::fprintf(stderr, "fuzz invariant failed: %s\n", what);
    std::abort();
  }
}

// Runs `f`, which must not throw: an lcagent::Error there is a finding (e.g. what a reader
// accepted, written back by the project's own writer, is refused when read again).
template <class F>
auto Must(const char* what, F&& f) -> decltype(f()) {
  try {
    return f();
  } catch (const Error& e) {
    std::fprintf(stderr, "fuzz invariant failed: %s: %s\n", what, e.what());
    std::abort();
  }
}

// A directory of this process's own under /dev/shm (memory: the readers that take a path cost a
// file write per input, not a disk write), or $TMPDIR, removed at exit. Each process of a
// `-jobs`/`-workers` run has its own, named by its pid.
inline const std::string& ScratchDir() {
  // Never destroyed: the exit handler that removes the directory runs after static destructors.
  static const std::string* dir = [] {
    std::error_code ec;
    std::filesystem::path base = std::filesystem::is_directory("/dev/shm", ec) ? "/dev/shm" : std::filesystem::temp_directory_path();
    const std::filesystem::path d = base / ("lcagent-fuzz-" + std::to_string(::getpid()));
    std::filesystem::remove_all(d, ec);
    std::filesystem::create_directories(d);
    auto* path = new std::string(d.string());
    std::atexit([] {
      std::error_code e;
      std::filesystem::remove_all(ScratchDir(), e);
    });
    return path;
  }();
  return *dir;
}

// Writes `size` bytes to `path` (replacing it) and returns the path.
inline std::string WriteFile(const std::string& path, const uint8_t* data, size_t size) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out.write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(size));
  out.close();
  if (!out) {
    std::fprintf(stderr, "fuzz harness: cannot write %s\n", path.c_str());
    std::abort();
  }
  return path;
}

// ScratchDir()/name holding the input.
inline std::string ScratchFile(const std::string& name, const uint8_t* data, size_t size) {
  return WriteFile(ScratchDir() + "/" + name, data, size);
}

}  // namespace lcagent::fuzz
