#include "io/png.h"

#include <cerrno>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <limits>
#include <memory>
#include <string>
#include <vector>

#include <stb_image.h>
#include <stb_image_write.h>
#include <zlib.h>

#include "core/error.h"
#include "io/image_ops.h"

// Debian's libstb (pkg-config "stb") has the stb_image and stb_image_write implementations compiled
// in (checked with `nm -D libstb.so | grep stbi_write_png`), so no STB_*_IMPLEMENTATION here.

namespace lcagent {
namespace {

constexpr uint8_t kPngSignature[8] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n'};

uint32_t ReadBigEndian32(const uint8_t* p) {
  return (uint32_t{p[0]} << 24) | (uint32_t{p[1]} << 16) | (uint32_t{p[2]} << 8) | uint32_t{p[3]};
}

// Printable chunk type ("IDAT"), with non-letters shown as '?', for error messages.
std::string ChunkName(const uint8_t* type) {
  std::string name(reinterpret_cast<const char*>(type), 4);
  for (char& c : name) {
    if (!((c >= 'A' && c <= 'Z') || (c >= 'a' && c <= 'z'))) c = '?';
  }
  return name;
}

// Walks the chunk list so a truncated or damaged file gets a precise message; stb alone says
// little more than "corrupt" and may accept a file cut inside its last IDAT.
void CheckPngStructure(const std::vector<uint8_t>& bytes, const std::string& path) {
  const std::string where = "ReadPng '" + path + "': ";
  if (bytes.size() < sizeof(kPngSignature) || std::memcmp(bytes.data(), kPngSignature, 8) != 0) {
    throw Error(where + "not a PNG file (missing the 8-byte PNG signature; " + std::to_string(bytes.size()) +
                " bytes)");
  }
  size_t pos = 8;
  bool first = true;
  while (true) {
    if (bytes.size() - pos < 8) {
      throw Error(where + "truncated: file ends at byte " + std::to_string(bytes.size()) +
                  " before the IEND chunk (re-write the file)");
    }
    const uint32_t length = ReadBigEndian32(bytes.data() + pos);
    const uint8_t* type = bytes.data() + pos + 4;
    const std::string name = ChunkName(type);
    if (length > 0x7fffffffu) {
      throw Error(where + "corrupt: chunk '" + name + "' at byte " + std::to_string(pos) + " claims " +
                  std::to_string(length) + " bytes");
    }
    if (first && name != "IHDR") {
      throw Error(where + "corrupt: first chunk is '" + name + "', expected 'IHDR'");
    }
    first = false;
    const size_t needed = 12 + static_cast<size_t>(length);
    if (bytes.size() - pos < needed) {
      throw Error(where + "truncated: chunk '" + name + "' at byte " + std::to_string(pos) + " needs " +
                  std::to_string(needed) + " bytes but the file ends at byte " + std::to_string(bytes.size()) +
                  " (re-write the file)");
    }
    const uint32_t stored_crc = ReadBigEndian32(type + 4 + length);
    const uint32_t crc = static_cast<uint32_t>(crc32(crc32(0L, Z_NULL, 0), type, 4 + length));
    if (crc != stored_crc) {
      throw Error(where + "corrupt: CRC mismatch in chunk '" + name + "' at byte " + std::to_string(pos));
    }
    pos += needed;
    if (name == "IEND") return;
  }
}

void AppendBytes(void* context, void* data, int size) {
  auto* out = static_cast<std::vector<uint8_t>*>(context);
  const auto* p = static_cast<const uint8_t*>(data);
  out->insert(out->end(), p, p + size);
}

// Reason a file could not be opened for writing, with the likely fix.
std::string OpenFailureReason(const std::string& path, int err) {
  const std::filesystem::path parent = std::filesystem::path(path).parent_path();
  std::error_code ec;
  if (!parent.empty() && !std::filesystem::is_directory(parent, ec)) {
    return "directory '" + parent.string() + "' does not exist (create it first)";
  }
  return std::string(std::strerror(err));
}

}  // namespace

void WritePng(const std::string& path, const RgbImage& image) {
  CheckImage(image, "WritePng '" + path + "'");
  std::vector<uint8_t> encoded;
  if (stbi_write_png_to_func(AppendBytes, &encoded, image.width, image.height, 3, image.pixels.data(),
                             image.width * 3) == 0) {
    throw Error("WritePng '" + path + "': PNG encoding failed (" + std::to_string(image.width) + "x" +
                std::to_string(image.height) + ")");
  }
  errno = 0;
  std::unique_ptr<std::FILE, int (*)(std::FILE*)> file(std::fopen(path.c_str(), "wb"), &std::fclose);
  if (!file) throw Error("WritePng '" + path + "': cannot open for writing: " + OpenFailureReason(path, errno));
  if (std::fwrite(encoded.data(), 1, encoded.size(), file.get()) != encoded.size()) {
    throw Error("WritePng '" + path + "': write failed: " + std::strerror(errno));
  }
  if (std::fclose(file.release()) != 0) {
    throw Error("WritePng '" + path + "': closing failed: " + std::strerror(errno));
  }
}

RgbImage ReadPng(const std::string& path) {
  errno = 0;
  std::unique_ptr<std::FILE, int (*)(std::FILE*)> file(std::fopen(path.c_str(), "rb"), &std::fclose);
  if (!file) throw Error("ReadPng '" + path + "': cannot open: " + std::strerror(errno));
  std::vector<uint8_t> bytes;
  uint8_t buffer[1 << 16];
  size_t got = 0;
  while ((got = std::fread(buffer, 1, sizeof(buffer), file.get())) > 0) bytes.insert(bytes.end(), buffer, buffer + got);
  if (std::ferror(file.get())) throw Error("ReadPng '" + path + "': read failed: " + std::strerror(errno));
  if (bytes.size() > static_cast<size_t>(std::numeric_limits<int>::max())) {
    throw Error("ReadPng '" + path + "': file too large (" + std::to_string(bytes.size()) + " bytes)");
  }
  CheckPngStructure(bytes, path);
  int width = 0, height = 0, channels = 0;
  std::unique_ptr<stbi_uc, void (*)(void*)> pixels(
      stbi_load_from_memory(bytes.data(), static_cast<int>(bytes.size()), &width, &height, &channels, 3),
      &stbi_image_free);
  if (!pixels) {
    const char* reason = stbi_failure_reason();
    throw Error("ReadPng '" + path + "': cannot decode: " + (reason ? reason : "unknown stb_image error"));
  }
  RgbImage image(width, height);
  std::memcpy(image.pixels.data(), pixels.get(), image.pixels.size());
  return image;
}

}  // namespace lcagent
