#include "core/files.h"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <nlohmann/json.hpp>

#include "core/error.h"

namespace lcagent {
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

std::string ReadTextFile(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  if (!f) throw Error("cannot read '" + path + "': " + std::strerror(errno));
  std::stringstream ss;
  ss << f.rdbuf();
  if (f.bad()) throw Error("cannot read '" + path + "': " + std::strerror(errno));
  return ss.str();
}

nlohmann::json ReadJsonFile(const std::string& path) {
  const std::string text = ReadTextFile(path);
  try {
    return nlohmann::json::parse(text);
  } catch (const nlohmann::json::exception& e) {
    throw Error(path + " is not valid JSON (" + e.what() + "); the file is corrupt");
  }
}

void WriteBytesFile(const std::string& path, const void* data, std::size_t size) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  if (!out) throw Error("cannot open '" + path + "' for writing: " + std::strerror(errno));
  out.write(static_cast<const char*>(data), static_cast<std::streamsize>(size));
  out.flush();
  if (!out) throw Error("cannot write '" + path + "' (" + std::to_string(size) + " bytes): " + std::strerror(errno));
  out.close();
  if (out.fail()) throw Error("cannot close '" + path + "': " + std::strerror(errno));
}

void WriteTextFile(const std::string& path, const std::string& text) { WriteBytesFile(path, text.data(), text.size()); }

void WriteFileAtomically(const std::string& path, const std::string& text, Durability durability) {
  ReplaceFile(path, [&](const std::string& tmp) { WriteTextFile(tmp, text); }, durability);
}

void ReplaceFile(const std::string& path, const std::function<void(const std::string& tmp)>& write,
                 Durability durability) {
  const std::string tmp = path + ".tmp";
  try {
    write(tmp);
    if (durability == Durability::kFsync) {
      PublishFile(tmp, path);
    } else if (std::rename(tmp.c_str(), path.c_str()) != 0) {
      throw Error("cannot rename '" + tmp + "' to '" + path + "': " + std::strerror(errno));
    }
  } catch (...) {
    std::error_code ec;
    std::filesystem::remove(tmp, ec);  // a full disk leaves no half-written temporary behind
    throw;
  }
}

void AppendLine(const std::string& path, const std::string& line) {
  std::ofstream f(path, std::ios::app);
  f << line << "\n";
  f.flush();
  if (!f) throw Error("cannot append to '" + path + "': " + std::strerror(errno));
}

void SyncFile(const std::string& path) { SyncPath(path, O_RDONLY, "file"); }

void SyncDirectory(const std::string& dir) { SyncPath(dir.empty() ? "." : dir, O_RDONLY | O_DIRECTORY, "directory"); }

void PublishFile(const std::string& tmp, const std::string& final_path) {
  SyncFile(tmp);
  if (std::rename(tmp.c_str(), final_path.c_str()) != 0) {
    throw Error("cannot rename '" + tmp + "' to '" + final_path + "': " + std::strerror(errno));
  }
  SyncDirectory(std::filesystem::path(final_path).parent_path().string());
}

}  // namespace lcagent
