// Making a finished file durable and visible in one step: fsync it, rename it into place, fsync
// its directory. rename(2) is atomic, so a reader (or a process after kill -9 or a power cut)
// sees either no file under the final name or the whole file, never a prefix of it.
#pragma once

#include <string>

namespace lcagent::store {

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

}  // namespace lcagent::store
