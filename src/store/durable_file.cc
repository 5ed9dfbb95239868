#include "store/durable_file.h"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>

#include "core/error.h"

namespace lcagent::store {
namespace {

void SyncPath(const std::string& path, int flags, const char* what) {
  const int fd = ::open(path.c_str(), flags | O_CLOEXEC);
  if (fd < 0) throw Error(std::string("cannot open ") + what + " '" + path + "' to fsync it: " + std::strerror(errno));
  if (::fsync(fd) != 0) {
    const int err = errno;
    ::close(fd);
    throw Error(std::string("fsync of ") + what + " '" + path + "' failed: " + std::strerror(err));
  }
  ::close(fd);
}

}  // namespace

void SyncFile(const std::string& path) { SyncPath(path, O_RDONLY, "file"); }

void SyncDirectory(const std::string& dir) { SyncPath(dir.empty() ? "." : dir, O_RDONLY | O_DIRECTORY, "directory"); }

void PublishFile(const std::string& tmp, const std::string& final_path) {
  SyncFile(tmp);
  if (std::rename(tmp.c_str(), final_path.c_str()) != 0) {
    throw Error("cannot rename '" + tmp + "' to '" + final_path + "': " + std::strerror(errno));
  }
  SyncDirectory(std::filesystem::path(final_path).parent_path().string());
}

}  // namespace lcagent::store
