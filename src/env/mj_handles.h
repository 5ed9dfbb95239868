// RAII owners for MuJoCo's model and data.
#pragma once

#include <memory>
#include <string>

#include <mujoco/mujoco.h>

namespace lcagent {

struct MjModelDeleter {
  void operator()(mjModel* m) const { mj_deleteModel(m); }
};
struct MjDataDeleter {
  void operator()(mjData* d) const { mj_deleteData(d); }
};

// Owning pointer to an mjModel.
using MjModelPtr = std::unique_ptr<mjModel, MjModelDeleter>;
// Owning pointer to an mjData.
using MjDataPtr = std::unique_ptr<mjData, MjDataDeleter>;

// Compiles an MJCF file; throws lcagent::Error with MuJoCo's message and the path.
MjModelPtr LoadModelFromXml(const std::string& path);

// Compiles MJCF text (tests write small scenes inline); throws lcagent::Error on failure.
MjModelPtr LoadModelFromString(const std::string& xml);

// Deep copy of a model: each env needs its own because eq_active is switched per env.
MjModelPtr CopyModel(const mjModel* m);

// Fresh data for a model.
MjDataPtr MakeData(const mjModel* m);

// Id of a named object, or throws lcagent::Error naming the kind and the missing name.
int RequireId(const mjModel* m, mjtObj type, const std::string& name);

}  // namespace lcagent
