// Phase 2, light sensing: the stimulus of each light sensor, its irradiance from every light
// (Webots PointLight attenuation, the cosine of incidence), with the direct term removed when
// a box stands between the sensor and the light. The boxes that may do so come from the
// occluder index (light_index.cpp), and a box that cut the robot off from a light last tick is
// tried first.
#include "robot_sensing.h"

namespace vehicles::sim {

using namespace detail;

void World::Impl::lightStimulus(RobotSensing& r, double* stimulus) {
  const std::size_t i = r.i;
  const GroupConstants& k = *r.k;
  SenseScratch& near = r.near;
  const double px = robots[i].pose.x_m, py = robots[i].pose.y_m;
  if (k.occlusion && !r.occluders_ready) {
    near.occluders.clear();
    near.end.clear();
    near.shadowed.clear();
    for (std::size_t l = 0; l < def.lights.size(); ++l) {
      // The box whose core cut this robot off from the light last tick most likely still does
      // (robots move millimetres per tick): then there is no need for the candidates.
      std::uint32_t& hint = blocker[i * def.lights.size() + l];
      double ux = 0.0, uy = 0.0, dh = 0.0;
      const bool aside = towardLight(l, px, py, ux, uy, dh);
      const bool kept = aside && hint != kNoBox && coreCrossed(hint, px, py, ux, uy, dh);
      if (!kept) {
        const std::size_t begin = near.occluders.size();
        occluderCandidates(l, px, py, near.occluders);
        hint = aside ? coreBlocker(px, py, ux, uy, dh, near.occluders, begin) : kNoBox;
      }
      near.end.push_back(near.occluders.size());
      near.shadowed.push_back(hint != kNoBox);
    }
    r.occluders_ready = true;
  }
  // (locals: the stores to stimulus could alias the context's members)
  const double c = r.c, s = r.s;
  const std::size_t count = r.group->sensors.size();
  SenseScratch* const occluders = k.occlusion ? &near : nullptr;
  if (lamps.empty()) {
    for (std::size_t n = 0; n < count; ++n) {
      const GroupConstants::Placed p = k.place(n, px, py, c, s);
      stimulus[n] = irradiance(p.x, p.y, k.z[n], p.dx, p.dy, occluders);
    }
    return;
  }
  for (std::size_t n = 0; n < count; ++n) {
    const GroupConstants::Placed p = k.place(n, px, py, c, s);
    stimulus[n] = irradiance(p.x, p.y, k.z[n], p.dx, p.dy, occluders) +
                  lampIrradiance(p.x, p.y, k.z[n], p.dx, p.dy, occluders != nullptr, i);
  }
}

bool World::Impl::towardLight(std::size_t l, double x, double y, double& ux, double& uy,
                              double& dh) const {
  const double lx = def.lights[l].x_m - x, ly = def.lights[l].y_m - y;
  dh = length(lx, ly);
  if (!(dh > 0)) return false;
  ux = lx / dh;
  uy = ly / dh;
  return true;
}

bool World::Impl::coreCrossed(std::uint32_t b, double x, double y, double ux, double uy,
                              double dh) const {
  return has_core[b] && rayBox(x, y, ux, uy, cores[b]) <= dh;
}

std::uint32_t World::Impl::coreBlocker(double x, double y, double ux, double uy, double dh,
                                       const std::vector<std::uint32_t>& candidates,
                                       std::size_t begin) const {
  for (std::size_t k = begin; k < candidates.size(); ++k) {
    if (coreCrossed(candidates[k], x, y, ux, uy, dh)) return candidates[k];
  }
  return kNoBox;
}

namespace {

// A light's attenuation and unoccluded direct term at (x, y, z) on a surface facing (nx, ny):
// it adds att * (ambient + direct), direct 0 when something blocks it.
struct LightTerm {
  double att, direct;
};
inline LightTerm lightTerm(const Light& light, double x, double y, double z, double nx, double ny) {
  const double lx = light.x_m - x, ly = light.y_m - y, lz = light.z_m - z;
  const double d = std::sqrt(lx * lx + ly * ly + lz * lz);
  const auto& a = light.attenuation;
  return {1.0 / branchless::max(a[0] + a[1] * d + a[2] * d * d, 1e-12),
          branchless::select(d > 0, light.intensity * branchless::max((nx * lx + ny * ly) / d, 0.0),
                             0.0)};
}

}  // namespace

inline double World::Impl::irradiance(double x, double y, double z, double nx, double ny,
                                      SenseScratch* occluders) const {
  double e = def.ambient_irradiance;
  for (std::size_t li = 0; li < def.lights.size(); ++li) {
    const Light& light = def.lights[li];
    const LightTerm term = lightTerm(light, x, y, z, nx, ny);
    const double att = term.att;
    double direct = term.direct;
    const std::size_t begin = li && occluders ? occluders->end[li - 1] : 0;
    const bool occludable =
        occluders && (occluders->shadowed[li] || begin < occluders->end[li]) && direct > 0;
    double ux = 0.0, uy = 0.0, dh = 0.0;
    // (a sensor right below the light has no segment to it, and nothing blocks it)
    if (occludable && towardLight(li, x, y, ux, uy, dh)) {
      auto& boxes = occluders->occluders;
      if (occluders->shadowed[li]) direct = 0.0;
      for (std::size_t k = begin; direct > 0 && k < occluders->end[li]; ++k) {
        ++occluders->occluder_tests;
        if (rayBox(x, y, ux, uy, frames[boxes[k]]) <= dh) {
          direct = 0.0;
          std::swap(boxes[begin], boxes[k]);
        }
      }
    }
    e += att * (light.ambient + direct);
  }
  return e;
}

// A light's contribution where a box between it and (x, y) may block its direct term (tested
// only when there is one to block).
double World::Impl::checkedTerm(const Light& light, double x, double y, double z, double nx,
                                double ny, bool occlusion) const {
  const LightTerm t = lightTerm(light, x, y, z, nx, ny);
  const bool lit = !occlusion || !(t.direct > 0) || !segmentBlocked(x, y, light.x_m, light.y_m);
  return t.att * (light.ambient + (lit ? t.direct : 0.0));
}

void World::Impl::placeLamps() {
  lamps.resize(lamp_robot.size());
  for (std::size_t k = 0; k < lamp_robot.size(); ++k) {
    const std::size_t i = lamp_robot[k];
    const LampModel& lamp = *robots[i].model->lamp;
    double c, s;
    trigOf(i, robots[i].pose.yaw_rad, c, s);
    const Pose& p = robots[i].pose;
    lamps[k] = {p.x_m + c * lamp.x_m - s * lamp.y_m,
                p.y_m + s * lamp.x_m + c * lamp.y_m,
                lamp.z_m,
                lamp.intensity,
                lamp.attenuation,
                lamp.ambient};
  }
}

double World::Impl::lampIrradiance(double x, double y, double z, double nx, double ny,
                                   bool occlusion, std::size_t self) const {
  double e = 0.0;
  for (std::size_t k = 0; k < lamps.size(); ++k) {
    if (lamp_robot[k] == self) continue;
    e += checkedTerm(lamps[k], x, y, z, nx, ny, occlusion);
  }
  return e;
}

double World::Impl::irradianceAt(double x, double y, double z, double nx, double ny, bool occlusion,
                                 std::size_t self) const {
  double e = def.ambient_irradiance;
  for (const Light& light : def.lights) e += checkedTerm(light, x, y, z, nx, ny, occlusion);
  return lamps.empty() ? e : e + lampIrradiance(x, y, z, nx, ny, occlusion, self);
}

double World::Impl::RobotSensing::irradiance(double x, double y, double z, double nx, double ny,
                                             bool occlusion) const {
  return impl.irradianceAt(x, y, z, nx, ny, occlusion, i);
}

SensorType lightSensorType() {
  SensorType t;
  t.name = "light";
  t.doc =
      "the irradiance from every light and other robots' lamps, with the cosine of "
      "incidence (the table's input)";
  t.params = {param::boolean("occlusion", true, "boxes between the sensor and a light block it")};
  t.rest = SensorType::Rest::FirstRow;
  t.stimulus = [](const SensingContext& context, const SensorGroupModel&, double* stimulus) {
    World::Impl::RobotSensing& r = World::Impl::RobotSensing::of(context, "light");
    r.impl.lightStimulus(r, stimulus);
  };
  return t;
}

}  // namespace vehicles::sim
