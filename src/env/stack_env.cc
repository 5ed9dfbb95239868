#include "env/stack_env.h"

#include <algorithm>
#include <cmath>
#include <cstring>

#include "core/assets.h"
#include "core/error.h"

namespace lcagent {
namespace {

// Radius of a sphere that bounds a 5 cm cube in any orientation: sqrt(3) * 0.025.
constexpr double kCubeBound = 0.0434;
constexpr double kToolRadius = 0.01;
// How far above an obstacle free-space travel stops and physical descent begins (m).
constexpr double kApproachGap = 0.012;
// Contacts closer than this count as touching (m); geoms carry a margin/gap so MuJoCo reports them.
constexpr double kTouchDistance = 0.001;

const char* kObjectNames[kNumColors] = {"red", "green", "blue"};

std::string FormatAction(const Action& a) {
  char buf[64];
  std::snprintf(buf, sizeof(buf), "(%.4f, %.4f)", a.x, a.y);
  return buf;
}

}  // namespace

StackEnv::StackEnv(StackEnvConfig config, Task task) : config_(std::move(config)), task_(std::move(task)) {
  if (config_.scene_path.empty()) config_.scene_path = AssetPath("stack_scene.xml");
  model_ = LoadModelFromXml(config_.scene_path);
  Init();
}

StackEnv::StackEnv(const mjModel* scene, StackEnvConfig config, Task task)
    : config_(std::move(config)), task_(std::move(task)), model_(CopyModel(scene)) {
  Init();
}

void StackEnv::Init() {
  if (config_.horizon < 1) throw Error("env: horizon must be at least 1, got " + std::to_string(config_.horizon));
  if (config_.workspace_half <= 0 || config_.workspace_half > 0.18) {
    throw Error("env: workspace_half must be in (0, 0.18] m to stay inside the basket");
  }
  const mjModel* m = model_.get();
  data_ = MakeData(m);
  const int tool_body = RequireId(m, mjOBJ_BODY, "tool");
  tool_mocap_ = m->body_mocapid[tool_body];
  if (tool_mocap_ < 0) throw Error("scene: body 'tool' must be a mocap body (mocap=\"true\")");
  suction_geom_ = RequireId(m, mjOBJ_GEOM, "suction");
  for (int i = 0; i < kNumColors; ++i) {
    const std::string name = kObjectNames[i];
    body_[i] = RequireId(m, mjOBJ_BODY, name);
    geom_[i] = RequireId(m, mjOBJ_GEOM, name + "_geom");
    const int joint = RequireId(m, mjOBJ_JOINT, name + "_joint");
    if (m->jnt_type[joint] != mjJNT_FREE) throw Error("scene: joint '" + name + "_joint' must be a free joint");
    qpos_[i] = m->jnt_qposadr[joint];
    dof_[i] = m->jnt_dofadr[joint];
    weld_[i] = RequireId(m, mjOBJ_EQUALITY, "grasp_" + name);
  }
  is_basket_geom_.assign(m->ngeom, false);
  for (int g = 0; g < m->ngeom; ++g) {
    const char* name = mj_id2name(m, mjOBJ_GEOM, g);
    is_basket_geom_[g] = name && std::strncmp(name, "basket_", 7) == 0;
  }
  // Report contacts up to 2 mm apart without activating them, so "touching" is read reliably.
  for (int g = 0; g < m->ngeom; ++g) {
    model_->geom_margin[g] = 0.002;
    model_->geom_gap[g] = 0.002;
  }
}

bool StackEnv::InWorkspace(const Action& a) const {
  const double h = config_.workspace_half;
  return std::isfinite(a.x) && std::isfinite(a.y) && std::abs(a.x) <= h && std::abs(a.y) <= h;
}

EnvSnapshot StackEnv::Snapshot() const {
  EnvSnapshot snap;
  snap.data.reset(mj_copyData(nullptr, model_.get(), data_.get()), [](mjData* d) { mj_deleteData(d); });
  for (int i = 0; i < kNumColors; ++i) {
    snap.weld_active[i] = model_->eq_active[weld_[i]];
    snap.weld_data.insert(snap.weld_data.end(), model_->eq_data + mjNEQDATA * weld_[i],
                          model_->eq_data + mjNEQDATA * (weld_[i] + 1));
  }
  snap.state = state_;
  snap.held_offset = held_offset_;
  snap.steps = steps_;
  snap.done = done_;
  return snap;
}

void StackEnv::Restore(const EnvSnapshot& snap) {
  if (!snap.data) throw Error("env: empty snapshot");
  mj_copyData(data_.get(), model_.get(), snap.data.get());
  for (int i = 0; i < kNumColors; ++i) {
    model_->eq_active[weld_[i]] = snap.weld_active[i];
    std::copy(snap.weld_data.begin() + mjNEQDATA * i, snap.weld_data.begin() + mjNEQDATA * (i + 1),
              model_->eq_data + mjNEQDATA * weld_[i]);
  }
  state_ = snap.state;
  held_offset_ = snap.held_offset;
  steps_ = snap.steps;
  done_ = snap.done;
}

int StackEnv::PhysicsStateSize() const {
  const mjModel* m = model_.get();
  return m->nq + m->nv + m->na + 7 * m->nmocap + kNumColors * (1 + mjNEQDATA) + 3 + 1 + 1;
}

std::vector<double> StackEnv::PhysicsState() const {
  const mjModel* m = model_.get();
  const mjData* d = data_.get();
  std::vector<double> s;
  s.reserve(std::size_t(PhysicsStateSize()));
  s.insert(s.end(), d->qpos, d->qpos + m->nq);
  s.insert(s.end(), d->qvel, d->qvel + m->nv);
  s.insert(s.end(), d->act, d->act + m->na);
  s.insert(s.end(), d->mocap_pos, d->mocap_pos + 3 * m->nmocap);
  s.insert(s.end(), d->mocap_quat, d->mocap_quat + 4 * m->nmocap);
  for (int i = 0; i < kNumColors; ++i) s.push_back(m->eq_active[weld_[i]]);
  for (int i = 0; i < kNumColors; ++i) s.insert(s.end(), m->eq_data + mjNEQDATA * weld_[i], m->eq_data + mjNEQDATA * (weld_[i] + 1));
  s.insert(s.end(), held_offset_.begin(), held_offset_.end());
  s.push_back(state_.held);
  s.push_back(d->time);
  return s;
}

void StackEnv::SetPhysicsState(const std::vector<double>& s) {
  const int n = PhysicsStateSize();
  if (static_cast<int>(s.size()) != n) {
    throw Error("env: a physics state of " + std::to_string(s.size()) + " doubles does not fit this scene, which needs " +
                std::to_string(n) + " (was it made with another scene file?)");
  }
  const double held_value = s[std::size_t(n - 2)];
  if (held_value != kNothingHeld && !(held_value >= 0 && held_value < kNumColors && held_value == std::floor(held_value))) {
    throw Error("env: a physics state names held object " + std::to_string(held_value) + " (-1 or 0..2 expected)");
  }
  mjModel* m = model_.get();
  mjData* d = data_.get();
  const double* p = s.data();
  auto take = [&p](mjtNum* into, int count) {
    std::copy(p, p + count, into);
    p += count;
  };
  take(d->qpos, m->nq);
  take(d->qvel, m->nv);
  take(d->act, m->na);
  take(d->mocap_pos, 3 * m->nmocap);
  take(d->mocap_quat, 4 * m->nmocap);
  for (int i = 0; i < kNumColors; ++i) m->eq_active[weld_[i]] = *p++ != 0.0 ? 1 : 0;
  for (int i = 0; i < kNumColors; ++i) take(m->eq_data + mjNEQDATA * weld_[i], mjNEQDATA);
  for (int k = 0; k < 3; ++k) held_offset_[std::size_t(k)] = *p++;
  const int held = static_cast<int>(*p++);
  d->time = *p++;
  mj_forward(m, d);
  state_.held = held;
  UpdateState();
}

void StackEnv::CheckAction(const Action& a) const {
  if (InWorkspace(a)) return;
  char range[64];
  std::snprintf(range, sizeof(range), "[-%.3f, %.3f]", config_.workspace_half, config_.workspace_half);
  throw Error("action " + FormatAction(a) + " is outside the workspace " + range + " x " + range +
              " m (basket centre at 0, 0); clamp actions or widen the workspace (--workspace HALF_WIDTH)");
}

const WorldState& StackEnv::Reset(uint64_t seed) {
  mj_resetData(model_.get(), data_.get());
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> pos(-config_.spawn_half, config_.spawn_half);
  std::uniform_real_distribution<double> yaw(-M_PI, M_PI);
  std::array<std::array<double, 2>, kNumColors> xy{};
  for (int i = 0; i < kNumColors; ++i) {
    for (int attempt = 0;; ++attempt) {
      if (attempt > 10000) {
        throw Error("env: cannot place 3 cubes " + std::to_string(config_.min_spawn_distance) +
                    " m apart within spawn_half " + std::to_string(config_.spawn_half) + " m");
      }
      xy[i] = {pos(rng), pos(rng)};
      bool ok = true;
      for (int j = 0; j < i; ++j)
        ok = ok && std::hypot(xy[i][0] - xy[j][0], xy[i][1] - xy[j][1]) >= config_.min_spawn_distance;
      if (ok) break;
    }
    const double a = yaw(rng);
    mjtNum* q = data_->qpos + qpos_[i];
    q[0] = xy[i][0];
    q[1] = xy[i][1];
    q[2] = kCubeHalf;
    q[3] = std::cos(a / 2);
    q[4] = 0;
    q[5] = 0;
    q[6] = std::sin(a / 2);
    model_->eq_active[weld_[i]] = 0;
  }
  SetTool({0, 0, config_.rest_height});
  steps_ = 0;
  done_ = false;
  state_.held = kNothingHeld;
  mj_forward(model_.get(), data_.get());
  StepResult scratch;
  Settle(scratch);
  UpdateState();
  return state_;
}

StepResult StackEnv::Step(const Action& action) {
  if (done_) throw Error("env: Step after the episode ended; call Reset first");
  CheckAction(action);
  StepResult r;
  if (state_.held == kNothingHeld) {
    Pick(action.x, action.y, r);
  } else {
    Place(action.x, action.y, r);
  }
  Settle(r);
  UpdateState();
  ++steps_;
  r.solved = TaskSolved(task_, state_, config_.on_top);
  r.reward = r.solved ? 1.0 : 0.0;
  r.done = r.solved || steps_ >= config_.horizon;
  done_ = r.done;
  return r;
}

void StackEnv::SetTool(const Vec3& p) {
  mjtNum* mp = data_->mocap_pos + 3 * tool_mocap_;
  mp[0] = p[0];
  mp[1] = p[1];
  mp[2] = p[2];
}

Vec3 StackEnv::Tool() const {
  const mjtNum* mp = data_->mocap_pos + 3 * tool_mocap_;
  return {mp[0], mp[1], mp[2]};
}

void StackEnv::TeleportTool(const Vec3& p) {
  SetTool(p);
  if (state_.held != kNothingHeld) {
    const int i = state_.held;
    mjtNum* q = data_->qpos + qpos_[i];
    for (int k = 0; k < 3; ++k) q[k] = p[k] + held_offset_[k];
    mju_zero(data_->qvel + dof_[i], 6);
  }
  mj_forward(model_.get(), data_.get());
  if (observer_) observer_(model_.get(), data_.get());
}

double StackEnv::ClearanceHeight(double x, double y, double radius, int ignore) const {
  double top = 0.0;  // basket floor
  for (int i = 0; i < kNumColors; ++i) {
    if (i == ignore) continue;
    const mjtNum* p = data_->xpos + 3 * body_[i];
    if (std::hypot(p[0] - x, p[1] - y) < radius + kCubeBound) top = std::max(top, p[2] + kCubeBound);
  }
  return top + kApproachGap;
}

void StackEnv::PhysicsStep(StepResult& r) {
  mj_step(model_.get(), data_.get());
  ++r.physics_steps;
  ++total_physics_steps_;
  if (observer_ && total_physics_steps_ % observer_every_ == 0) observer_(model_.get(), data_.get());
}

void StackEnv::set_physics_observer(std::function<void(const mjModel*, const mjData*)> observer, int every) {
  observer_ = std::move(observer);
  observer_every_ = std::max(1, every);
}

bool StackEnv::TouchesSomething(int geom, int ignore_geom) const {
  for (int c = 0; c < data_->ncon; ++c) {
    const mjContact& con = data_->contact[c];
    if (con.dist > kTouchDistance) continue;
    if (con.geom1 == geom && con.geom2 != ignore_geom) return true;
    if (con.geom2 == geom && con.geom1 != ignore_geom) return true;
  }
  return false;
}

void StackEnv::Pick(double x, double y, StepResult& r) {
  r.primitive = Primitive::kPickNothing;
  TeleportTool({x, y, ClearanceHeight(x, y, kToolRadius, -1)});
  // Descend until the suction cup touches an object or the basket.
  const double dz = config_.descend_speed * model_->opt.timestep;
  const int max_steps = static_cast<int>(0.5 / dz);
  // MuJoCo never collides a mocap body with world geoms (both are static), so the floor is a height.
  for (int k = 0; k < max_steps && Tool()[2] > 0.0 && !TouchesSomething(suction_geom_, -1); ++k) {
    Vec3 t = Tool();
    t[2] = std::max(t[2] - dz, 0.0);
    SetTool(t);
    PhysicsStep(r);
  }
  // Grasp the topmost object touched.
  int best = -1;
  for (int c = 0; c < data_->ncon; ++c) {
    const mjContact& con = data_->contact[c];
    if (con.dist > kTouchDistance) continue;
    const int other = con.geom1 == suction_geom_ ? con.geom2 : con.geom2 == suction_geom_ ? con.geom1 : -1;
    for (int i = 0; i < kNumColors; ++i) {
      if (other == geom_[i] && (best < 0 || data_->xpos[3 * body_[i] + 2] > data_->xpos[3 * body_[best] + 2])) {
        best = i;
      }
    }
  }
  if (best >= 0) {
    Grasp(best);
    r.primitive = Primitive::kPick;
  }
  // Lift with physics until the held object (or the tool) clears the other objects, then travel.
  const double lift_dz = config_.lift_speed * model_->opt.timestep;
  const double clear = ClearanceHeight(x, y, best >= 0 ? kCubeBound : kToolRadius, best) +
                       (best >= 0 ? -held_offset_[2] + kCubeBound : 0.0);
  for (int k = 0; k < 1000 && Tool()[2] < clear; ++k) {
    Vec3 t = Tool();
    t[2] += lift_dz;
    SetTool(t);
    PhysicsStep(r);
  }
  TeleportTool({x, y, std::max(Tool()[2], config_.rest_height)});
}

void StackEnv::Place(double x, double y, StepResult& r) {
  r.primitive = Primitive::kPlace;
  const int held = state_.held;
  // Carry the object through free space to just above whatever lies under (x, y).
  const double bottom_below_tool = -held_offset_[2] + kCubeBound;
  TeleportTool({x, y, ClearanceHeight(x, y, kCubeBound, held) + bottom_below_tool});
  const double dz = config_.descend_speed * model_->opt.timestep;
  const int max_steps = static_cast<int>(0.5 / dz);
  for (int k = 0; k < max_steps && !TouchesSomething(geom_[held], suction_geom_); ++k) {
    Vec3 t = Tool();
    t[2] -= dz;
    SetTool(t);
    PhysicsStep(r);
  }
  Release();
  // Back the tool off the released object before it settles.
  const double lift_dz = config_.lift_speed * model_->opt.timestep;
  const double target = Tool()[2] + 0.03;
  while (Tool()[2] < target) {
    Vec3 t = Tool();
    t[2] += lift_dz;
    SetTool(t);
    PhysicsStep(r);
  }
  TeleportTool({x, y, std::max(Tool()[2], config_.rest_height)});
}

void StackEnv::Grasp(int object) {
  const mjtNum* tp = data_->mocap_pos + 3 * tool_mocap_;
  const mjtNum* cp = data_->xpos + 3 * body_[object];
  const mjtNum* cq = data_->xquat + 4 * body_[object];
  // The tool keeps the identity orientation, so the object's pose in the tool frame is the world
  // offset and the world orientation. Without this relpose the weld would snap the object onto the tool.
  for (int k = 0; k < 3; ++k) held_offset_[k] = cp[k] - tp[k];
  mjtNum* eq = model_->eq_data + mjNEQDATA * weld_[object];
  mju_zero(eq, mjNEQDATA);
  for (int k = 0; k < 3; ++k) eq[3 + k] = held_offset_[k];
  for (int k = 0; k < 4; ++k) eq[6 + k] = cq[k];
  eq[10] = 1.0;  // torquescale
  model_->eq_active[weld_[object]] = 1;
  state_.held = object;
}

void StackEnv::Release() {
  if (state_.held == kNothingHeld) return;
  model_->eq_active[weld_[state_.held]] = 0;
  state_.held = kNothingHeld;
}

void StackEnv::Settle(StepResult& r) {
  constexpr int kMinSteps = 20;
  constexpr double kMaxSpeed = 0.01, kMaxSpin = 0.1;
  for (int k = 0; k < config_.max_settle_steps; ++k) {
    PhysicsStep(r);
    if (k + 1 < kMinSteps || (k % 5) != 0) continue;
    bool resting = true;
    for (int i = 0; i < kNumColors && resting; ++i) {
      const mjtNum* v = data_->qvel + dof_[i];
      resting = mju_norm3(v) < kMaxSpeed && mju_norm3(v + 3) < kMaxSpin;
    }
    if (resting) break;
  }
  mj_forward(model_.get(), data_.get());
}

WorldState StackEnv::ObserveState() const {
  WorldState state;
  state.held = state_.held;
  for (int i = 0; i < kNumColors; ++i) {
    for (int k = 0; k < 3; ++k) state.objects[i].pos[k] = data_->xpos[3 * body_[i] + k];
    for (int k = 0; k < 4; ++k) state.objects[i].quat[k] = data_->xquat[4 * body_[i] + k];
  }
  state.tool_pos = Tool();
  auto object_of = [&](int geom) {
    for (int i = 0; i < kNumColors; ++i)
      if (geom_[i] == geom) return i;
    return -1;
  };
  for (int c = 0; c < data_->ncon; ++c) {
    const mjContact& con = data_->contact[c];
    if (con.dist > kTouchDistance) continue;
    const int a = object_of(con.geom1), b = object_of(con.geom2);
    auto mark = [&](int obj, int other_geom, int other_obj) {
      if (obj < 0) return;
      if (other_obj >= 0) state.objects[obj].touches[other_obj] = true;
      if (is_basket_geom_[other_geom]) state.objects[obj].touches_basket = true;
      if (other_geom == suction_geom_) state.objects[obj].touches_tool = true;
    };
    mark(a, con.geom2, b);
    mark(b, con.geom1, a);
  }
  return state;
}

}  // namespace lcagent
