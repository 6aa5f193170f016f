// Phase 2, light sensing's index: for each light, the boxes that may occlude it by direction
// from it (LightIndex, in world_state.h), and each box's core; built when the world is made
// and again when a robot with a larger sensor offset joins.
#include "world_state.h"

namespace vehicles::sim {

using namespace detail;

void World::Impl::buildLightIndex() {
  light_index.clear();
  cores.clear();
  has_core.clear();
  const double shrink_m = padded(max_sensor_offset_m);
  for (BoxFrame core : frames) {
    core.hx -= shrink_m;
    core.hy -= shrink_m;
    has_core.push_back(core.hx > 0 && core.hy > 0);
    cores.push_back(core);
  }
  for (const Light& light : def.lights) {
    LightIndex li;
    li.x = light.x_m;
    li.y = light.y_m;
    std::vector<std::vector<LightIndex::Entry>> bins(LightIndex::kBins);
    for (std::size_t k = 0; k < def.boxes.size(); ++k) {
      const Box& b = def.boxes[k];
      const double r = padded(0.5 * std::hypot(b.size_x_m, b.size_y_m) + max_sensor_offset_m);
      const double wx = b.x_m - li.x, wy = b.y_m - li.y;
      const double d = std::hypot(wx, wy);
      LightIndex::Entry e{0.0, b.x_m, b.y_m, r * r, static_cast<std::uint32_t>(k)};
      if (d <= r * (1 + 1e-9)) {  // about the light: every direction
        for (auto& bin : bins) bin.push_back(e);
        continue;
      }
      e.min_d = std::max(0.0, (d - r) * (1 - 1e-12) - 1e-12);
      // The tangent directions, the circle's angular extent seen from the light.
      const double sin_a = r / d, cos_a = std::sqrt(1 - sin_a * sin_a);
      const double ux = wx / d, uy = wy / d;
      const double lo = LightIndex::pseudoAngle(ux * cos_a + uy * sin_a, uy * cos_a - ux * sin_a);
      const double hi = LightIndex::pseudoAngle(ux * cos_a - uy * sin_a, uy * cos_a + ux * sin_a);
      const int b0 = LightIndex::binOf(lo) - 1;
      int b1 = LightIndex::binOf(hi) + 1;
      if (hi < lo) b1 += LightIndex::kBins;  // across the pseudo-angle's zero
      for (int bi = b0; bi <= b1; ++bi) {
        bins[static_cast<std::size_t>((bi + LightIndex::kBins) % LightIndex::kBins)].push_back(e);
      }
    }
    li.start.assign(1, 0);
    for (auto& bin : bins) {
      std::stable_sort(bin.begin(), bin.end(),
                       [](const auto& p, const auto& q) { return p.min_d < q.min_d; });
      li.entries.insert(li.entries.end(), bin.begin(), bin.end());
      li.start.push_back(static_cast<std::uint32_t>(li.entries.size()));
    }
    light_index.push_back(std::move(li));
  }
}

void World::Impl::occluderCandidates(std::size_t l, double x, double y,
                                     std::vector<std::uint32_t>& out) const {
  const LightIndex& li = light_index[l];
  const double vx = x - li.x, vy = y - li.y;
  const double d2 = vx * vx + vy * vy;
  const double d = std::sqrt(d2);
  const int bin = li.bin(x, y);
  for (std::uint32_t k = li.start[bin]; k < li.start[bin + 1]; ++k) {
    const LightIndex::Entry& e = li.entries[k];
    if (e.min_d > d) break;
    // Does the segment from the light to (x, y) come within the circle's radius?
    const double wx = e.cx - li.x, wy = e.cy - li.y;
    const double t = d2 > 0 ? std::clamp((wx * vx + wy * vy) / d2, 0.0, 1.0) : 0.0;
    const double ex = wx - t * vx, ey = wy - t * vy;
    if (ex * ex + ey * ey <= e.r2) out.push_back(e.box);
  }
}

}  // namespace vehicles::sim
