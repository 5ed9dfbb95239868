#include "core/text_file.h"

#include <cerrno>
#include <cstring>
#include <fstream>

#include "core/error.h"

namespace lcagent {

void WriteTextFile(const std::string& path, const std::string& text) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  if (!out) throw Error("cannot open '" + path + "' for writing: " + std::strerror(errno));
  out << text;
  out.flush();
  if (!out) throw Error("cannot write '" + path + "' (" + std::to_string(text.size()) + " bytes): " + std::strerror(errno));
  out.close();
  if (out.fail()) throw Error("cannot close '" + path + "': " + std::strerror(errno));
}

}  // namespace lcagent
