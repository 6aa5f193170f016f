// The limit's step (limit.h): per robot sensing, deciding and integration fused in one pass,
// then the collisions. Every formula is the library's, operation for operation, so that the
// results are bit-identical: proximity_sensing.cpp, light_sensing.cpp, sensing.cpp (lookup
// table and noise), behaviors.cpp (wiring, avoid_obstacles, cruise), arbiters.cpp
// (subsumption), kinematics.cpp and collisions.cpp. Fusing is sound because sensing reads only
// the robot's own pose and the snapshot of discs taken before the pass.
#include "limit.h"

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstring>

#include "limit_geometry.h"
#include "vehicles/core/random.h"

namespace vehicles::bench {

using namespace limit;

void LimitWorld::step() {
  for (std::size_t k = 0; k < x_.size(); ++k) {
    const std::uint32_t i = robot_grid_.items[k];
    discs_[k] = {x_[i], y_[i], i};
    disc_of_[i] = static_cast<std::uint32_t>(k);
  }
  for (std::size_t i = 0; i < x_.size(); ++i) senseDecideMove(i);
  collide();
  ++tick_;
}

void LimitWorld::senseDecideMove(std::size_t i) {
  if (trig_bits_[i] != std::bit_cast<std::uint64_t>(yaw_[i])) {
    trig_bits_[i] = std::bit_cast<std::uint64_t>(yaw_[i]);
    cos_[i] = std::cos(yaw_[i]);
    sin_[i] = std::sin(yaw_[i]);
  }
  const double px = x_[i], py = y_[i], c = cos_[i], s = sin_[i];
  double stimulus[8], prox[8], lit[8];
  proximity(i, px, py, c, s, stimulus);
  lookUp(prox_, i, stimulus, prox);
  light(i, px, py, c, s, stimulus);
  lookUp(lit_, i, stimulus, lit);

  // fear: uncrossed excitatory wiring, linear transfer.
  double drive0 = 0.0, drive1 = 0.0, strongest = 0.0;
  for (int j = 0; j < 8; ++j) {
    const double v = std::clamp(lit[j], 0.0, 1.0);
    strongest = std::max(strongest, v);
    drive0 += fear_w0_[j] * v;
    drive1 += fear_w1_[j] * v;
  }
  const double fear_activation = strongest > fear_threshold_ ? strongest : 0.0;
  // avoid_obstacles, evaluated every tick (subsumption evaluates every layer): its kept turn
  // direction is state.
  double left = 0.0, right = 0.0, front = 0.0;
  for (int j = 0; j < 8; ++j) {
    if (!avoid_seen_[j]) continue;
    const double v = std::clamp(prox[j], 0.0, 1.0);
    if (avoid_side_[j] > 0) left = std::max(left, v);
    if (avoid_side_[j] < 0) right = std::max(right, v);
    front = std::max(front, v);
  }
  double avoid_left = 0.0, avoid_right = 0.0, avoid_activation = 0.0;
  if (front <= avoid_threshold_) {
    turn_sign_[i] = 0;
  } else {
    if (turn_sign_[i] == 0) turn_sign_[i] = right > left ? -1 : 1;
    const double turn = avoid_gain_ * front * turn_sign_[i];
    const double forward = avoid_speed_ * std::max(0.0, 1.0 - avoid_slowdown_ * front);
    avoid_left = unit(forward + turn);
    avoid_right = unit(forward - turn);
    avoid_activation = front;
  }
  // subsumption: the first active layer (the controller's clamp of it changes nothing).
  double command_left = 0.0, command_right = 0.0;
  if (fear_activation > 0.0) {
    command_left = unit(fear_bias_ + fear_gain_ * drive0);
    command_right = unit(fear_bias_ + fear_gain_ * drive1);
  } else if (avoid_activation > 0.0) {
    command_left = avoid_left;
    command_right = avoid_right;
  } else if (cruise_activation_ > 0.0) {
    command_left = command_right = cruise_speed_;
  }
  px_[i] = x_[i];
  py_[i] = y_[i];
  pyaw_[i] = yaw_[i];
  integrate(i, command_left, command_right);
}

void LimitWorld::proximity(std::size_t i, double px, double py, double c, double s,
                           double* stimulus) {
  // What the rays may reach, culled as the library's gatherNear culls.
  const double reach = reach_m_;
  const bool walls =
      !(px - reach > 0 && px + reach < width_m_ && py - reach > 0 && py + reach < height_m_);
  near_boxes_.clear();
  near_discs_.clear();
  if (++stamp_ == 0) {
    std::fill(box_seen_.begin(), box_seen_.end(), 0);
    stamp_ = 1;
  }
  const double reach2 = reach * reach;
  forEach(box_grid_, px - reach, py - reach, px + reach, py + reach, [&](std::uint32_t b) {
    if (boxDistance2(px, py, boxes_[b]) <= reach2 && box_seen_[b] != stamp_) {
      box_seen_[b] = stamp_;
      near_boxes_.push_back(b);
    }
  });
  const double rreach = reach + radius_m_, limit = reach + radius_m_;
  const std::uint32_t self = disc_of_[i];
  forEachIndex(robot_grid_, px - rreach, py - rreach, px + rreach, py + rreach,
               [&](std::uint32_t k) {
                 const double dx = discs_[k].x - px, dy = discs_[k].y - py;
                 if (dx * dx + dy * dy <= limit * limit && k != self) near_discs_.push_back(k);
               });
  if (!walls && near_boxes_.empty() && near_discs_.empty()) {
    std::fill_n(stimulus, 8, std::min(ray_horizontal_m_ / cos_elevation_, ray_m_));
    return;
  }
  for (int n = 0; n < 8; ++n) {
    const Group& g = prox_;
    const double x = px + c * g.x[n] - s * g.y[n], y = py + s * g.x[n] + c * g.y[n];
    const double dx = c * g.cos_yaw[n] - s * g.sin_yaw[n];
    const double dy = s * g.cos_yaw[n] + c * g.sin_yaw[n];
    const double z = g.z[n], rise = tan_elevation_;
    double best = ray_horizontal_m_;
    if (walls) {
      best = nearerHit(best, wallExit(x, y, dx, dy, width_m_, height_m_), z, rise, wall_height_m_);
    }
    for (const std::uint32_t b : near_boxes_) {
      best = nearerHit(best, rayBox(x, y, dx, dy, boxes_[b]), z, rise, boxes_[b].top);
    }
    for (const std::uint32_t k : near_discs_) {
      best = nearerHit(best, rayDisc(x, y, dx, dy, discs_[k].x, discs_[k].y, radius_m_), z, rise,
                       robot_top_m_);
    }
    stimulus[n] = std::min(best / cos_elevation_, ray_m_);
  }
}

void LimitWorld::light(std::size_t i, double px, double py, double c, double s, double* stimulus) {
  // Per light, the box whose core shadowed the robot last tick, or else the index's candidates.
  const std::size_t lights = lights_.size();
  occluders_.clear();
  for (std::size_t l = 0; l < lights; ++l) {
    const Lamp& li = lights_[l];
    std::uint32_t& hint = hint_[i * lights + l];
    double ux = 0.0, uy = 0.0, dh = 0.0;
    const bool aside = toward(li.x, li.y, px, py, ux, uy, dh);
    const auto crossed = [&](std::uint32_t b) {
      return has_core_[b] && rayBox(px, py, ux, uy, cores_[b]) <= dh;
    };
    if (!(aside && hint != kNoBox && crossed(hint))) {
      const std::size_t begin = occluders_.size();
      const double vx = px - li.x, vy = py - li.y;
      const double d2 = vx * vx + vy * vy;
      const double d = std::sqrt(d2);
      const int bin = binOf(pseudoAngle(px - li.x, py - li.y));
      for (std::uint32_t k = li.start[bin]; k < li.start[bin + 1]; ++k) {
        const Entry& e = li.entries[k];
        if (e.min_d > d) break;
        const double wx = e.cx - li.x, wy = e.cy - li.y;
        const double t = d2 > 0 ? std::clamp((wx * vx + wy * vy) / d2, 0.0, 1.0) : 0.0;
        const double ex = wx - t * vx, ey = wy - t * vy;
        if (ex * ex + ey * ey <= e.r2) occluders_.push_back(e.box);
      }
      hint = kNoBox;
      for (std::size_t k = begin; aside && k < occluders_.size(); ++k) {
        if (crossed(occluders_[k])) {
          hint = occluders_[k];
          break;
        }
      }
    }
    end_[l] = static_cast<std::uint32_t>(occluders_.size());
    shadowed_[l] = hint != kNoBox;
  }
  for (int n = 0; n < 8; ++n) {
    const Group& g = lit_;
    const double x = px + c * g.x[n] - s * g.y[n], y = py + s * g.x[n] + c * g.y[n];
    const double nx = c * g.cos_yaw[n] - s * g.sin_yaw[n];
    const double ny = s * g.cos_yaw[n] + c * g.sin_yaw[n];
    const double z = g.z[n];
    double e = ambient_irradiance_;
    for (std::size_t l = 0; l < lights; ++l) {
      const Lamp& li = lights_[l];
      const double lx = li.x - x, ly = li.y - y, lz = li.z - z;
      const double d = std::sqrt(lx * lx + ly * ly + lz * lz);
      const double att = 1.0 / bl::max(li.a0 + li.a1 * d + li.a2 * d * d, 1e-12);
      double direct = bl::select(d > 0, li.intensity * bl::max((nx * lx + ny * ly) / d, 0.0), 0.0);
      const std::uint32_t begin = l ? end_[l - 1] : 0;
      double ux = 0.0, uy = 0.0, dh = 0.0;
      if ((shadowed_[l] || begin < end_[l]) && direct > 0 && toward(li.x, li.y, x, y, ux, uy, dh)) {
        if (shadowed_[l]) direct = 0.0;
        for (std::uint32_t k = begin; direct > 0 && k < end_[l]; ++k) {
          if (rayBox(x, y, ux, uy, boxes_[occluders_[k]]) <= dh) {
            direct = 0.0;
            std::swap(occluders_[begin], occluders_[k]);
          }
        }
      }
      e += att * (li.ambient + direct);
    }
    stimulus[n] = e;
  }
}

void LimitWorld::lookUp(const Group& g, std::size_t i, const double* stimulus,
                        double* value) const {
  RandomStream noise(seed_, i, tick_, g.purpose);
  const Table& t = g.table;
  const std::size_t last = t.input.size() - 1;
  for (int n = 0; n < 8; ++n) {
    const double xc = bl::clamp(stimulus[n], t.input[0], t.input[last]);
    double raw, sigma;
    if (xc >= t.input[last]) {
      raw = t.value[last];
      sigma = t.noise[last];
    } else {
      std::size_t lo = 0;
      for (std::size_t k = 1; k < last; ++k) lo += t.input[k] <= xc;
      const double dx = xc - t.input[lo];
      raw = t.value[lo] + dx * t.value_slope[lo];
      sigma = t.noise[lo] + dx * t.noise_slope[lo];
    }
    if (g.noisy && sigma > 0) raw *= 1.0 + sigma * noise.normal();
    raw = bl::clamp(raw, g.raw_min, g.raw_max);
    value[n] = bl::clamp((raw - g.raw_none) * g.inverse_span, 0.0, 1.0);
  }
}

void LimitWorld::integrate(std::size_t i, double left, double right) {
  const double wl = std::clamp(left, -1.0, 1.0) * max_wheel_rad_s_;
  const double wr = std::clamp(right, -1.0, 1.0) * max_wheel_rad_s_;
  const double v = 0.5 * wheel_radius_m_ * (wl + wr);
  const double w = wheel_radius_m_ * (wr - wl) / axle_m_;
  const int steps =
      std::max(1, static_cast<int>(std::ceil(std::abs(v) * dt_s_ / (0.25 * radius_m_))));
  const double h = dt_s_ / steps;
  for (int k = 0; k < steps; ++k) {
    const auto trig = [&](double yaw, double& c, double& s) {
      const std::uint64_t bits = std::bit_cast<std::uint64_t>(yaw);
      if (trig_bits_[i] != bits) {
        trig_bits_[i] = bits;
        cos_[i] = std::cos(yaw);
        sin_[i] = std::sin(yaw);
      }
      c = cos_[i];
      s = sin_[i];
    };
    double c0, s0;
    trig(yaw_[i], c0, s0);
    if (std::abs(w) < 1e-12) {
      x_[i] += v * h * c0;
      y_[i] += v * h * s0;
    } else {
      const double yaw1 = yaw_[i] + w * h;
      double c1, s1;
      trig(yaw1, c1, s1);
      x_[i] += v / w * (s1 - s0);
      y_[i] -= v / w * (c1 - c0);
      yaw_[i] = yaw1;
    }
    if (steps > 1 && k + 1 < steps) resolveStatic(i);
  }
  yaw_[i] = wrapAngle(yaw_[i]);
}

std::uint64_t LimitWorld::poseHash() const {
  std::uint64_t h = 0xcbf29ce484222325ull;
  for (std::size_t i = 0; i < x_.size(); ++i) {
    for (double v : {x_[i], y_[i], yaw_[i]}) {
      unsigned char bytes[sizeof v];
      std::memcpy(bytes, &v, sizeof v);
      for (unsigned char b : bytes) h = (h ^ b) * 0x100000001b3ull;
    }
  }
  return h;
}

}  // namespace vehicles::bench
