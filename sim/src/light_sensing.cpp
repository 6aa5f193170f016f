// Phase 2, light sensing: the stimulus of each light sensor, its irradiance from every light
// (Webots PointLight attenuation, the cosine of incidence), with the direct term removed when
// a box stands between the sensor and the light. The boxes that may do so come from the
// occluder index (light_index.cpp), and a box that cut the robot off from a light last tick is
// tried first.
#include "world_state.h"

namespace vehicles::sim {

using namespace detail;

void World::Impl::lightStimulus(std::size_t i, const SensorGroupModel& g, const GroupConstants& k,
                                double c, double s, SenseScratch& near, bool& occluders_ready,
                                double* stimulus) {
  const double px = robots[i].pose.x_m, py = robots[i].pose.y_m;
  if (g.occlusion && !occluders_ready) {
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
    occluders_ready = true;
  }
  for (std::size_t n = 0; n < g.sensors.size(); ++n) {
    const GroupConstants::Placed p = k.place(n, px, py, c, s);
    stimulus[n] = irradiance(p.x, p.y, k.z[n], p.dx, p.dy, g.occlusion ? &near : nullptr);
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

inline double World::Impl::irradiance(double x, double y, double z, double nx, double ny,
                                      SenseScratch* occluders) const {
  double e = def.ambient_irradiance;
  for (std::size_t li = 0; li < def.lights.size(); ++li) {
    const Light& light = def.lights[li];
    const double lx = light.x_m - x, ly = light.y_m - y, lz = light.z_m - z;
    const double d = std::sqrt(lx * lx + ly * ly + lz * lz);
    const auto& a = light.attenuation;
    const double att = 1.0 / branchless::max(a[0] + a[1] * d + a[2] * d * d, 1e-12);
    double direct = branchless::select(
        d > 0, light.intensity * branchless::max((nx * lx + ny * ly) / d, 0.0), 0.0);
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

}  // namespace vehicles::sim
