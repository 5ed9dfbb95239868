#include "env/appearance_variety.h"

#include <algorithm>
#include <cmath>
#include <random>
#include <string>
#include <vector>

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

// Sets geom g to a primitive spanning the segment a -> b (in the tool's frame): a capsule or
// cylinder of radius r, or a box of half-widths r and r * aspect along it.
void Segment(mjModel* m, int g, int type, const double a[3], const double b[3], double r, double aspect = 1.0) {
  double axis[3] = {b[0] - a[0], b[1] - a[1], b[2] - a[2]};
  const double len = std::max(mju_norm3(axis), 1e-4);
  m->geom_type[g] = type;
  for (int k = 0; k < 3; ++k) m->geom_pos[3 * g + k] = 0.5 * (a[k] + b[k]);
  mju_quatZ2Vec(m->geom_quat + 4 * g, axis);
  mjtNum* size = m->geom_size + 3 * g;
  size[0] = r;
  if (type == mjGEOM_BOX) {
    size[1] = r * aspect;
    size[2] = 0.5 * len;
  } else {
    size[1] = 0.5 * len;
    size[2] = 0;
  }
}

// The segment of half-length `half` through c, horizontal at azimuth az.
void Across(const double c[3], double half, double az, double a[3], double b[3]) {
  a[0] = c[0] - half * std::cos(az), a[1] = c[1] - half * std::sin(az), a[2] = c[2];
  b[0] = c[0] + half * std::cos(az), b[1] = c[1] + half * std::sin(az), b[2] = c[2];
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
  for (int i = 0; i < kHolderGeoms; ++i) {
    const std::string name = "holder_" + std::to_string(i);
    holders_[i] = ranges_.holder_fraction > 0 ? RequireId(scene, mjOBJ_GEOM, name.c_str()) : -1;
  }
  drawn_geoms_ = {suction_, rod_};
  for (int g : holders_)
    if (g >= 0) drawn_geoms_.push_back(g);
}

void AppearanceVariety::Restore() {
  for (int g : drawn_geoms_) {
    model_->geom_type[g] = original_->geom_type[g];
    model_->geom_group[g] = original_->geom_group[g];
    model_->geom_sameframe[g] = original_->geom_sameframe[g];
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
  // Its own stream, so that the tool's draws below are those of a file made without holders.
  std::mt19937_64 holder_rng(DeriveSeed(seed, 0x401de5));
  holder_ = varied_ && ranges_.holder_fraction > 0 &&
            std::uniform_real_distribution<double>(0.0, 1.0)(holder_rng) < ranges_.holder_fraction;
  if (varied_) {
    // The tool: colour, shape among primitives, size; the rod may lean (an arm from the side).
    const int suction_types[] = {mjGEOM_CYLINDER, mjGEOM_BOX, mjGEOM_SPHERE, mjGEOM_CAPSULE, mjGEOM_ELLIPSOID};
    const int rod_types[] = {mjGEOM_CYLINDER, mjGEOM_BOX, mjGEOM_CAPSULE};
    for (int g : {suction_, rod_}) {
      // Drawn value, saturation, hue: the order in which GCC evaluated these as the arguments of
      // one call, so that every compiler makes the files GCC made (a call's argument order is
      // unspecified). The same holds for every draw below that was once an argument.
      const double v = in(0.3, 1.0), sat = in(0.0, ranges_.max_saturation), h = u(rng);
      HsvToRgb(h, sat, v, model_->geom_rgba + 4 * g);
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
  if (holder_) DrawHolder(holder_rng());
  mj_copyData(data_.get(), model_.get(), d);
  // Positions from the sample's state; cameras and lights from the look (targetbody cameras aim anew).
  mj_kinematics(model_.get(), data_.get());
  mj_camlight(model_.get(), data_.get());
  return model_.get();
}

void AppearanceVariety::DrawHolder(uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  auto in = [&](double lo, double hi) { return lo + (hi - lo) * u(rng); };
  mjModel* m = model_.get();
  // The tool is not drawn; the holder stands in its place. The tool's frame: z = 0 is where it
  // touches a cube's top face, so a held 5 cm cube fills z in [-0.05, 0] around the z axis.
  m->geom_group[suction_] = 5;
  m->geom_group[rod_] = 5;
  // Colours: skin-like in about a third of the holders, otherwise any hue at the tool's saturation
  // bound (so no part looks like a cube); parts share the colour or have their own.
  auto colour = [&](float* rgba) {
    // Value, saturation, hue, in the order GCC evaluated them as arguments (see Apply).
    if (u(rng) < 0.35) {
      const double v = in(0.55, 0.95), sat = in(0.25, 0.6), h = in(0.02, 0.10);
      HsvToRgb(h, sat, v, rgba);
    } else {
      const double v = in(0.3, 1.0), sat = in(0.0, ranges_.max_saturation), h = u(rng);
      HsvToRgb(h, sat, v, rgba);
    }
    rgba[3] = 1.0f;
  };
  float base[4], fingers[4], arm[4], sleeve[4];
  colour(base);
  const bool one_colour = u(rng) < 0.7;
  std::copy_n(base, 4, fingers);
  std::copy_n(base, 4, arm);
  if (!one_colour) colour(fingers), colour(arm);
  colour(sleeve);
  auto show = [&](int slot, const float* rgba) {
    const int g = holders_[slot];
    m->geom_group[g] = 0;
    m->geom_sameframe[g] = 0;  // compiled at the body's frame; its own pose from now on
    m->geom_rbound[g] = 10.0;  // never culled
    const double shade = in(0.92, 1.08);
    for (int k = 0; k < 3; ++k) m->geom_rgba[4 * g + k] = static_cast<float>(std::clamp(rgba[k] * shade, 0.0, 1.0));
    m->geom_rgba[4 * g + 3] = 1.0f;
    return g;
  };
  const int segment_types[] = {mjGEOM_CAPSULE, mjGEOM_CAPSULE, mjGEOM_CYLINDER, mjGEOM_BOX};
  // A part: its aspect, then its type, then its shade (show): the order GCC evaluated them in as
  // the arguments of one call (see Apply).
  auto part = [&](int slot, const float* rgba, const double a[3], const double b[3], double r, double lo, double hi) {
    const double aspect = in(lo, hi);
    const int type = segment_types[rng() % 4];
    Segment(m, show(slot, rgba), type, a, b, r, aspect);
  };

  // Slot 0: the palm, a plate or block over the cube (up to 11 cm across), tilted a little.
  const double hx = in(0.025, 0.055), hy = in(0.025, 0.055), hz = in(0.006, 0.02);
  const double ox = in(-0.02, 0.02), oy = in(-0.02, 0.02), lift = in(0.0, 0.008);
  {
    const int g = show(0, base);
    const int palm_types[] = {mjGEOM_BOX, mjGEOM_BOX, mjGEOM_CYLINDER, mjGEOM_ELLIPSOID};
    m->geom_type[g] = palm_types[rng() % 4];
    mjtNum* size = m->geom_size + 3 * g;
    size[0] = hx, size[1] = m->geom_type[g] == mjGEOM_CYLINDER ? hz : hy, size[2] = m->geom_type[g] == mjGEOM_ELLIPSOID ? 1.3 * hz : hz;
    const double pos[3] = {ox, oy, hz + lift};
    std::copy_n(pos, 3, m->geom_pos + 3 * g);
    mjtNum yaw[4], tilt[4];
    const double up[3] = {0, 0, 1}, az = in(0.0, 2 * M_PI), axis[3] = {std::cos(az), std::sin(az), 0};
    mju_axisAngle2Quat(yaw, up, in(0.0, 2 * M_PI));
    mju_axisAngle2Quat(tilt, axis, in(0.0, 12.0) * M_PI / 180);
    mju_mulQuat(m->geom_quat + 4 * g, tilt, yaw);
  }
  const double top = 2 * hz + lift;
  // Slot 1: at times a second block on the palm (a heel, a knuckle row, a flange).
  if (u(rng) < 0.6) {
    const double az = in(0.0, 2 * M_PI), half = in(0.015, 0.045), r = in(0.008, 0.02);
    const double c[3] = {ox + in(-0.5, 0.5) * hx, oy + in(-0.5, 0.5) * hy, top + in(0.0, 0.5) * r};
    double a[3], b[3];
    Across(c, half, az, a, b);
    part(1, base, a, b, r, 0.6, 1.6);
  }
  // Slots 2-7: a row of up to six fingers on one side of the cube, at times one opposite (a
  // thumb); hanging over the cube's side (covering part of it) or reaching out and down.
  const int n_fingers = static_cast<int>(rng() % 7);
  const bool thumb = n_fingers >= 2 && u(rng) < 0.5;
  const double theta = in(0.0, 2 * M_PI), rf = in(0.006, 0.013), gap = in(0.001, 0.006), shift = in(-0.01, 0.01);
  const int finger_type = segment_types[rng() % 4];
  const bool curled_all = u(rng) < 0.6, mixed = u(rng) < 0.2;
  const int row = n_fingers - (thumb ? 1 : 0);
  for (int i = 0; i < n_fingers; ++i) {
    const bool is_thumb = thumb && i == n_fingers - 1;
    const double th = is_thumb ? theta + M_PI + in(-0.4, 0.4) : theta;
    const double n[2] = {std::cos(th), std::sin(th)}, t[2] = {-std::sin(th), std::cos(th)};
    const double s = is_thumb ? 0.0 : (i - 0.5 * (row - 1)) * (2 * rf + gap) + shift;
    const double r = rf * in(0.85, 1.15), len = in(0.03, 0.075);
    const bool curled = mixed ? u(rng) < 0.5 : curled_all;
    double a[3], b[3];
    if (curled) {
      const double rho = 0.025 + r + in(0.0, 0.012), inward = in(0.0, 0.006);
      a[0] = rho * n[0] + s * t[0], a[1] = rho * n[1] + s * t[1], a[2] = in(0.0, 0.02);
      b[0] = a[0] - inward * n[0], b[1] = a[1] - inward * n[1], b[2] = a[2] - len;
    } else {
      const double rho = in(0.02, 0.05), elev = in(-50.0, 10.0) * M_PI / 180;
      a[0] = rho * n[0] + s * t[0], a[1] = rho * n[1] + s * t[1], a[2] = in(0.0, 0.02);
      b[0] = a[0] + len * std::cos(elev) * n[0], b[1] = a[1] + len * std::cos(elev) * n[1], b[2] = a[2] + len * std::sin(elev);
    }
    const double aspect = in(0.7, 1.4);  // before the shade, as GCC evaluated them (see Apply)
    Segment(m, show(2 + i, fingers), finger_type, a, b, r, aspect);
  }
  // Slots 8-9: the arm, entering from any side at 20-75 degrees up, 2.4-8 cm thick, at times
  // with a thicker sleeve of its own colour further out.
  const double phi = in(0.0, 2 * M_PI), elev = in(20.0, 75.0) * M_PI / 180, ra = in(0.012, 0.04), la = in(0.25, 0.5);
  const double dir[3] = {std::cos(elev) * std::cos(phi), std::cos(elev) * std::sin(phi), std::sin(elev)};
  const double start[3] = {ox + 0.8 * hx * std::cos(phi), oy + 0.8 * hy * std::sin(phi), top + 0.5 * ra};
  const double end[3] = {start[0] + la * dir[0], start[1] + la * dir[1], start[2] + la * dir[2]};
  part(8, arm, start, end, ra, 0.7, 1.4);
  if (u(rng) < 0.5) {
    const double f = in(0.5, 0.8);
    const double a[3] = {start[0] + f * la * dir[0], start[1] + f * la * dir[1], start[2] + f * la * dir[2]};
    const double b[3] = {end[0] + 0.15 * dir[0], end[1] + 0.15 * dir[1], end[2] + 0.15 * dir[2]};
    const double radius = ra * in(1.15, 1.6);  // radius, type, shade: as GCC evaluated them (see Apply)
    const int type = u(rng) < 0.5 ? mjGEOM_CYLINDER : mjGEOM_BOX;
    Segment(m, show(9, sleeve), type, a, b, radius, 1.0);
  }
  // Slots 10-11: at times a block where the arm meets the palm (a wrist) or on the palm.
  for (int slot = 10; slot < 12; ++slot) {
    if (u(rng) >= 0.4) continue;
    const double r = in(0.01, 0.03), half = in(0.005, 0.03), az = in(0.0, 2 * M_PI);
    const double c[3] = {slot == 10 ? start[0] : ox + in(-0.5, 0.5) * hx, slot == 10 ? start[1] : oy + in(-0.5, 0.5) * hy,
                         slot == 10 ? start[2] : top + 0.5 * r};
    double a[3], b[3];
    Across(c, half, az, a, b);
    part(slot, base, a, b, r, 0.6, 1.6);
  }
}

}  // namespace lcagent
