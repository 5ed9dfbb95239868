#include "env/appearance_variety.h"

#include <algorithm>
#include <cmath>
#include <random>

#include "core/rng.h"

namespace lcagent {
namespace {

// HSV (h in [0, 1)) to RGB.
void HsvToRgb(double h, double s, double v, float* rgb) {
  const double c = v * s, hp = h * 6.0, x = c * (1 - std::fabs(std::fmod(hp, 2.0) - 1)), m = v - c;
  double r = 0, g = 0, b = 0;
  if (hp < 1) r = c, g = x;
  else if (hp < 2) r = x, g = c;
  else if (hp < 3) g = c, b = x;
  else if (hp < 4) g = x, b = c;
  else if (hp < 5) r = x, b = c;
  else r = c, b = x;
  rgb[0] = static_cast<float>(r + m);
  rgb[1] = static_cast<float>(g + m);
  rgb[2] = static_cast<float>(b + m);
}

}  // namespace

AppearanceVariety::AppearanceVariety(const mjModel* scene, AppearanceRanges ranges)
    : ranges_(ranges), model_(CopyModel(scene)), original_(CopyModel(scene)), data_(MakeData(scene)) {
  suction_ = RequireId(scene, mjOBJ_GEOM, "suction");
  rod_ = RequireId(scene, mjOBJ_GEOM, "tool_rod");
  light_ = RequireId(scene, mjOBJ_LIGHT, "key");
  cameras_[0] = RequireId(scene, mjOBJ_CAMERA, "front_left");
  cameras_[1] = RequireId(scene, mjOBJ_CAMERA, "front_right");
  tool_body_ = RequireId(scene, mjOBJ_BODY, "tool");
}

void AppearanceVariety::Restore() {
  for (int g : {suction_, rod_}) {
    model_->geom_type[g] = original_->geom_type[g];
    std::copy_n(original_->geom_size + 3 * g, 3, model_->geom_size + 3 * g);
    std::copy_n(original_->geom_pos + 3 * g, 3, model_->geom_pos + 3 * g);
    std::copy_n(original_->geom_quat + 4 * g, 4, model_->geom_quat + 4 * g);
    std::copy_n(original_->geom_rgba + 4 * g, 4, model_->geom_rgba + 4 * g);
    model_->geom_rbound[g] = original_->geom_rbound[g];
  }
  std::copy_n(original_->light_pos + 3 * light_, 3, model_->light_pos + 3 * light_);
  std::copy_n(original_->light_diffuse + 3 * light_, 3, model_->light_diffuse + 3 * light_);
  for (int k = 0; k < 3; ++k) {
    model_->vis.headlight.ambient[k] = original_->vis.headlight.ambient[k];
    model_->vis.headlight.diffuse[k] = original_->vis.headlight.diffuse[k];
  }
  for (int cam : cameras_) {
    std::copy_n(original_->cam_pos + 3 * cam, 3, model_->cam_pos + 3 * cam);
    model_->cam_fovy[cam] = original_->cam_fovy[cam];
  }
}

const mjModel* AppearanceVariety::Apply(const mjData* d, uint64_t seed) {
  Restore();
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  auto in = [&](double lo, double hi) { return lo + (hi - lo) * u(rng); };
  varied_ = u(rng) < ranges_.fraction;
  if (varied_) {
    // The tool: colour, shape among primitives, size; the rod may lean (an arm from the side).
    const int suction_types[] = {mjGEOM_CYLINDER, mjGEOM_BOX, mjGEOM_SPHERE, mjGEOM_CAPSULE, mjGEOM_ELLIPSOID};
    const int rod_types[] = {mjGEOM_CYLINDER, mjGEOM_BOX, mjGEOM_CAPSULE};
    for (int g : {suction_, rod_}) {
      HsvToRgb(u(rng), in(0.0, ranges_.max_saturation), in(0.3, 1.0), model_->geom_rgba + 4 * g);
    }
    model_->geom_type[suction_] = suction_types[rng() % 5];
    const double cup = in(1.0, ranges_.suction_scale_max);
    mjtNum* ss = model_->geom_size + 3 * suction_;
    ss[0] *= cup;
    ss[1] = model_->geom_type[suction_] == mjGEOM_SPHERE ? ss[0] : ss[1] * in(1.0, 2.5);
    if (model_->geom_type[suction_] == mjGEOM_BOX || model_->geom_type[suction_] == mjGEOM_ELLIPSOID) ss[2] = ss[1], ss[1] = ss[0] * in(0.6, 1.4);
    // The cup's bottom stays where contact happens (z = 0 of the tool).
    const double cup_half = model_->geom_type[suction_] == mjGEOM_BOX || model_->geom_type[suction_] == mjGEOM_ELLIPSOID ? ss[2]
                            : model_->geom_type[suction_] == mjGEOM_CAPSULE ? ss[0] + ss[1] : ss[1];
    model_->geom_pos[3 * suction_ + 2] = cup_half;
    model_->geom_type[rod_] = rod_types[rng() % 3];
    mjtNum* rs = model_->geom_size + 3 * rod_;
    rs[0] *= in(1.0, ranges_.rod_scale_max);
    if (model_->geom_type[rod_] == mjGEOM_BOX) rs[2] = rs[1], rs[1] = rs[0] * in(0.6, 1.6);
    const double half_len = model_->geom_type[rod_] == mjGEOM_BOX ? rs[2] : rs[1];
    const double tilt = in(0.0, ranges_.rod_tilt_max_deg) * M_PI / 180.0, az = in(0.0, 2 * M_PI);
    // Rotate about the horizontal axis perpendicular to the lean direction, and move the rod's
    // centre so its lower end stays on the cup.
    const double axis[3] = {-std::sin(az), std::cos(az), 0.0};
    mjtNum q[4];
    mju_axisAngle2Quat(q, axis, tilt);
    std::copy_n(q, 4, model_->geom_quat + 4 * rod_);
    const double base = 2 * cup_half;
    model_->geom_pos[3 * rod_ + 0] = half_len * std::sin(tilt) * std::cos(az);
    model_->geom_pos[3 * rod_ + 1] = half_len * std::sin(tilt) * std::sin(az);
    model_->geom_pos[3 * rod_ + 2] = base + half_len * std::cos(tilt);
    for (int g : {suction_, rod_}) model_->geom_rbound[g] = 10.0;  // never culled
    // Lights and cameras.
    for (int k = 0; k < 3; ++k) model_->light_pos[3 * light_ + k] += in(-ranges_.light_jitter, ranges_.light_jitter);
    const double diffuse = in(1 - ranges_.light_jitter, 1 + ranges_.light_jitter);
    const double head = in(1 - ranges_.light_jitter, 1 + ranges_.light_jitter);
    for (int k = 0; k < 3; ++k) {
      model_->light_diffuse[3 * light_ + k] = static_cast<float>(model_->light_diffuse[3 * light_ + k] * diffuse);
      model_->vis.headlight.ambient[k] = static_cast<float>(model_->vis.headlight.ambient[k] * head);
      model_->vis.headlight.diffuse[k] = static_cast<float>(model_->vis.headlight.diffuse[k] * head);
    }
    for (int cam : cameras_) {
      for (int k = 0; k < 3; ++k) model_->cam_pos[3 * cam + k] += in(-ranges_.camera_jitter, ranges_.camera_jitter);
      model_->cam_fovy[cam] += in(-ranges_.fovy_jitter_deg, ranges_.fovy_jitter_deg);
    }
  }
  mj_copyData(data_.get(), model_.get(), d);
  // Positions from the sample's state; cameras and lights from the look (targetbody cameras aim anew).
  mj_kinematics(model_.get(), data_.get());
  mj_camlight(model_.get(), data_.get());
  return model_.get();
}

}  // namespace lcagent
