#include "env/mj_handles.h"

#include <cstdio>
#include <fstream>
#include <mutex>

#include "core/error.h"

namespace lcagent {
namespace {

// mj_loadXML with a virtual file system is not in 2.2.2's public API for strings, so string XML
// goes through a temporary file. MuJoCo's XML parser keeps global state: serialise compiles.
std::mutex& CompileMutex() {
  static std::mutex mu;
  return mu;
}

}  // namespace

MjModelPtr LoadModelFromXml(const std::string& path) {
  {
    std::ifstream probe(path);
    if (!probe) throw Error("cannot open scene file '" + path + "'; check the path or set LCAGENT_ASSETS");
  }
  char err[1024] = {0};
  mjModel* m = nullptr;
  {
    std::lock_guard<std::mutex> lock(CompileMutex());
    m = mj_loadXML(path.c_str(), nullptr, err, sizeof(err));
  }
  if (!m) throw Error("MuJoCo could not compile '" + path + "': " + err);
  return MjModelPtr(m);
}

MjModelPtr LoadModelFromString(const std::string& xml) {
  char name[] = "/tmp/lcagent_sceneXXXXXX.xml";
  int fd = mkstemps(name, 4);
  if (fd < 0) throw Error("cannot create a temporary file for an inline MJCF scene");
  {
    FILE* f = fdopen(fd, "w");
    std::fwrite(xml.data(), 1, xml.size(), f);
    std::fclose(f);
  }
  try {
    MjModelPtr m = LoadModelFromXml(name);
    std::remove(name);
    return m;
  } catch (...) {
    std::remove(name);
    throw;
  }
}

MjModelPtr CopyModel(const mjModel* m) {
  mjModel* copy = mj_copyModel(nullptr, m);
  if (!copy) throw Error("mj_copyModel failed (out of memory?)");
  return MjModelPtr(copy);
}

MjDataPtr MakeData(const mjModel* m) {
  mjData* d = mj_makeData(m);
  if (!d) throw Error("mj_makeData failed (out of memory?)");
  return MjDataPtr(d);
}

int RequireId(const mjModel* m, mjtObj type, const std::string& name) {
  const int id = mj_name2id(m, type, name.c_str());
  if (id < 0) {
    throw Error("scene has no " + std::string(mju_type2Str(type)) + " named '" + name +
                "'; the stacking scene must define it (see assets/stack_scene.xml)");
  }
  return id;
}

}  // namespace lcagent
