// Whole files read and written with every failure reported, and the two ways a finished file is
// made visible: by a rename (a reader, or a resume after kill -9, never sees half of it) and by a
// durable publish (fsync before and after the rename, so a power cut cannot lose it either).
// A result file that silently stays empty (full disk, missing directory) would pass for a finished
// run, so every write checks its open, write, flush and close.
#pragma once

#include <chrono>
#include <cstddef>
#include <functional>
#include <string>

#include <nlohmann/json_fwd.hpp>

namespace lcagent {

// The whole file; throws lcagent::Error naming the path and the reason.
std::string ReadTextFile(const std::string& path);
// The file parsed as JSON; throws lcagent::Error naming the file when it cannot be read or is not
// valid JSON.
nlohmann::json ReadJsonFile(const std::string& path);

// Writes `text` to `path` (truncating it) in place; throws lcagent::Error naming the path.
void WriteTextFile(const std::string& path, const std::string& text);
// The same for `size` bytes at `data`: the open, the write, the flush and the close checked.
void WriteBytesFile(const std::string& path, const void* data, std::size_t size);

// How WriteFileAtomically makes the new file visible.
enum class Durability {
  kRename,  // write PATH.tmp, rename over PATH: atomic for readers and kill -9
  kFsync,   // and fsync the file before and its directory after the rename: survives a power cut
};
// Replaces `path` with `text` atomically; throws lcagent::Error naming the path and the step.
void WriteFileAtomically(const std::string& path, const std::string& text, Durability durability = Durability::kRename);
// The one mechanism behind every whole-file write: `write` writes the complete file at the
// temporary path it is given (path + ".tmp"), which is then made visible as `path` as `durability`
// says. When `write` or the rename throws (whatever the exception), the temporary is removed and
// the exception goes on: nothing is left under either name unless the whole file made it, and a
// file already under `path` stays as it was.
void ReplaceFile(const std::string& path, const std::function<void(const std::string& tmp)>& write,
                 Durability durability = Durability::kRename);

// Appends one line (and a newline) to `path`; throws lcagent::Error naming it on failure.
void AppendLine(const std::string& path, const std::string& line);

// Flushes `path`'s data and metadata to the disk (fsync); throws lcagent::Error naming the path
// and the reason (EIO, ENOSPC: a write the page cache accepted can still fail here).
void SyncFile(const std::string& path);
// Flushes the entries of directory `dir` (a create, rename or unlink in it survives a power cut
// only after this); throws as SyncFile.
void SyncDirectory(const std::string& dir);
// Publishes a complete file: SyncFile(tmp), rename(tmp, final_path) (replacing one of that name),
// SyncDirectory(final_path's directory). Throws naming the step, the paths and the reason; `tmp`
// is left for the caller to remove.
void PublishFile(const std::string& tmp, const std::string& final_path);

// Seconds of the steady clock since `since` (phase timings).
inline double SecondsSince(std::chrono::steady_clock::time_point since) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - since).count();
}

}  // namespace lcagent
