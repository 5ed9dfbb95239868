#include "env/scene_sampler.h"

#include <algorithm>
#include <cmath>
#include <random>

#include "core/error.h"
#include "core/rng.h"
#include "env/sparseness.h"

namespace lcagent {
namespace {

// Long enough for the longest script (stack of three + nothing else); success never ends it early.
StackEnvConfig SamplerConfig(StackEnvConfig c) {
  c.horizon = 100;
  return c;
}

// Task that is never solved by a scripted scene, so the episode never ends early.
Task NeverSolved() { return SequenceTask({{Color::kRed, Color::kGreen}, {Color::kBlue, Color::kRed}}); }

}  // namespace

std::string SceneKindName(SceneKind k) {
  switch (k) {
    case SceneKind::kRandomLayout: return "random_layout";
    case SceneKind::kHeld: return "held";
    case SceneKind::kStackTwo: return "stack_two";
    case SceneKind::kStackTwoHeld: return "stack_two_held";
    case SceneKind::kStackThree: return "stack_three";
    case SceneKind::kBeside: return "beside";
    case SceneKind::kOverhang: return "overhang";
    case SceneKind::kRandomPolicy: return "random_policy";
    case SceneKind::kHeldInMotion: return "held_in_motion";
  }
  return "?";
}

SceneKind ParseSceneKind(const std::string& name) {
  std::string names;
  for (int k = 0; k < kNumSceneKinds; ++k) {
    if (SceneKindName(static_cast<SceneKind>(k)) == name) return static_cast<SceneKind>(k);
    names += (k ? ", " : "") + SceneKindName(static_cast<SceneKind>(k));
  }
  throw Error("unknown scene kind '" + name + "'; kinds: " + names);
}

SceneKind SceneKindFor(uint64_t seed, uint64_t index, double in_motion) {
  if (in_motion > 0 && static_cast<double>(DeriveSeed(seed ^ 0x3071011u, index) >> 11) * 0x1.0p-53 < in_motion) {
    return SceneKind::kHeldInMotion;
  }
  // Percent weights of the kinds, in enum order (kHeldInMotion only through `in_motion`).
  static constexpr std::array<int, kNumSceneKinds> kWeights = {10, 15, 20, 10, 15, 10, 10, 10, 0};
  int r = static_cast<int>(DeriveSeed(seed ^ 0x5ce7e5u, index) % 100);
  for (int k = 0; k < kNumSceneKinds; ++k) {
    if (r < kWeights[k]) return static_cast<SceneKind>(k);
    r -= kWeights[k];
  }
  return SceneKind::kRandomLayout;
}

namespace {

// X's bottom at least 1 cm above the floor and above the top of every cube whose footprint it
// overlaps.
bool HeldClear(const WorldState& s, Color x) {
  constexpr double kClearance = 0.01;
  const Vec3& p = s.object(x).pos;
  double surface = 0.0;
  for (Color o : kAllColors) {
    if (o == x) continue;
    const Vec3& q = s.object(o).pos;
    if (std::fabs(p[0] - q[0]) < 2 * kCubeHalf && std::fabs(p[1] - q[1]) < 2 * kCubeHalf) {
      surface = std::max(surface, q[2] + kCubeHalf);
    }
  }
  return p[2] - kCubeHalf >= surface + kClearance;
}

}  // namespace

SceneSampler::SceneSampler(const mjModel* scene, StackEnvConfig config)
    : env_(scene, SamplerConfig(std::move(config)), NeverSolved()) {}

void SceneSampler::PickAt(Color c) {
  const Vec3 p = env_.state().object(c).pos;
  env_.Step({p[0], p[1]});
}

void SceneSampler::PlaceNear(Color support, double dx, double dy) {
  const Vec3 p = env_.state().object(support).pos;
  const double h = env_.config().workspace_half;
  env_.Step({std::clamp(p[0] + dx, -h, h), std::clamp(p[1] + dy, -h, h)});
}

const WorldState& SceneSampler::Sample(SceneKind kind, uint64_t seed) {
  env_.Reset(seed);
  std::mt19937_64 rng(DeriveSeed(seed, 7));
  std::array<Color, kNumColors> order = kAllColors;
  std::shuffle(order.begin(), order.end(), rng);
  const Color x = order[0], y = order[1], z = order[2];
  std::uniform_real_distribution<double> jitter(-0.012, 0.012), angle(-M_PI, M_PI);
  auto polar = [&](double r_lo, double r_hi) {
    const double r = std::uniform_real_distribution<double>(r_lo, r_hi)(rng), a = angle(rng);
    return std::array<double, 2>{r * std::cos(a), r * std::sin(a)};
  };
  switch (kind) {
    case SceneKind::kRandomLayout: break;
    case SceneKind::kHeld: PickAt(x); break;
    case SceneKind::kStackTwo:
      PickAt(x);
      PlaceNear(y, jitter(rng), jitter(rng));
      break;
    case SceneKind::kStackTwoHeld:
      PickAt(x);
      PlaceNear(y, jitter(rng), jitter(rng));
      PickAt(z);
      break;
    case SceneKind::kStackThree:
      PickAt(x);
      PlaceNear(y, jitter(rng), jitter(rng));
      PickAt(z);
      PlaceNear(x, jitter(rng), jitter(rng));
      break;
    case SceneKind::kBeside: {
      PickAt(x);
      const auto d = polar(0.052, 0.07);
      PlaceNear(y, d[0], d[1]);
      break;
    }
    case SceneKind::kOverhang: {
      PickAt(x);
      const auto d = polar(0.03, 0.05);
      PlaceNear(y, d[0], d[1]);
      break;
    }
    case SceneKind::kRandomPolicy: {
      const int n = std::uniform_int_distribution<int>(1, 6)(rng);
      for (int k = 0; k < n; ++k) env_.Step(RandomAction(env_.config(), rng));
      break;
    }
    case SceneKind::kHeldInMotion: {
      // Every physics moment of picking X and placing it on Y in which X is held clear of the floor
      // and the other cubes, as a demonstration video shows them (the sampled scenes otherwise
      // hold a cube only at the carry height); one of them at random. Moments with X resting on
      // something are left out: just after the grasp and just before the release the picture is
      // that of just before the grasp and just after the release, so no image tells them apart.
      // (The free-space travel is a teleport: its moments are the carry height.)
      std::vector<std::vector<double>> held;
      env_.set_physics_observer(
          [&](const mjModel*, const mjData*) {
            if (env_.state().held == static_cast<int>(x) && HeldClear(env_.ObserveState(), x)) {
              held.push_back(env_.PhysicsState());
            }
          },
          5);
      PickAt(x);
      PlaceNear(y, jitter(rng), jitter(rng));
      env_.set_physics_observer(nullptr);
      if (!held.empty()) env_.SetPhysicsState(held[std::uniform_int_distribution<size_t>(0, held.size() - 1)(rng)]);
      break;
    }
  }
  return env_.state();
}

}  // namespace lcagent
