// Uses an installed lcagent through find_package(lcagent): one expert stack in the env, then the
// asset directory the installed library found (it must be the installed one).
#include <cstdio>

#include "core/assets.h"
#include "core/task.h"
#include "env/stack_env.h"
#include "env/world_state.h"

int main() {
  lcagent::StackEnv env({}, lcagent::ParseTask("Stack the red object on the blue object"));
  const lcagent::WorldState& s = env.Reset(2);
  const auto red = s.object(lcagent::Color::kRed).pos, blue = s.object(lcagent::Color::kBlue).pos;
  env.Step({red[0], red[1]});
  const lcagent::StepResult r = env.Step({blue[0], blue[1]});
  std::printf("reward %.0f solved %d\nassets %s\n", r.reward, int(r.solved), lcagent::AssetDir().c_str());
  return r.solved ? 0 : 1;
}
