// Phase 1, radio delivery: the messages robots sent in the previous tick, to every receiver in
// reach (range, apertures, boxes in the way, channel, loss, the receive buffer), in sender id
// order; each delivery is a "received" event.
#include <algorithm>
#include <cmath>

#include "vehicles/core/random.h"
#include "world_state.h"

namespace vehicles::sim {

using namespace detail;

void World::Impl::deliver() {
  delivered = 0;
  senders.clear();
  unlimited_senders.clear();
  finite_sender.assign(robots.size(), 0);
  double max_range_m = 0.0;  // over finite-range senders
  for (std::size_t s = 0; s < robots.size(); ++s) {
    if (robots[s].outbox.empty()) continue;
    const RadioModel& radio = robots[s].model->radio;
    if (!radio.enabled) {
      robots[s].outbox.clear();  // sent into a disabled radio: lost
      continue;
    }
    senders.push_back(int(s));
    if (radio.range_m < 0) {
      unlimited_senders.push_back(int(s));
    } else {
      finite_sender[s] = 1;
      max_range_m = std::max(max_range_m, radio.range_m);
    }
  }
  // Nothing sent and every inbox already empty: nothing to do (in a world without radio
  // traffic, this saves going through every robot's state once more).
  if (senders.empty() && !inboxes_filled) return;
  inboxes_filled = false;
  const std::size_t limited = senders.size() - unlimited_senders.size();
  const double window_m = padded(max_range_m);
  const double window_cells = std::pow(2 * window_m / robot_grid.cell_m + 2, 2);
  const bool by_grid = limited > 0 && window_cells < static_cast<double>(limited);
  if (by_grid && in_reach.capacity() < senders.size()) in_reach.reserve(senders.size());
  for (std::size_t r = 0; r < robots.size(); ++r) {
    RobotState& rx = robots[r];
    rx.percept.inbox.clear();
    const RadioModel& rr = rx.model->radio;
    if (!rr.enabled || senders.empty()) continue;
    RandomStream loss(def.seed, r, tick, "radio-loss");
    if (by_grid) {
      in_reach.assign(unlimited_senders.begin(), unlimited_senders.end());
      const double x = rx.pose.x_m, y = rx.pose.y_m;
      robot_grid.query(x - window_m, y - window_m, x + window_m, y + window_m,
                       [&](std::uint32_t j) {
                         if (finite_sender[j]) in_reach.push_back(static_cast<int>(j));
                       });
      std::sort(in_reach.begin(), in_reach.end());
    }
    const std::size_t buffer = rr.buffer_size >= 0 ? static_cast<std::size_t>(rr.buffer_size)
                                                   : std::numeric_limits<std::size_t>::max();
    for (int s : by_grid ? in_reach : senders) {
      // A full receive buffer takes no more (the later senders' loss draws would decide only
      // messages it drops): the work stays in the buffer's size, not in the senders'.
      if (rx.percept.inbox.size() >= buffer) break;
      if (s == static_cast<int>(r)) continue;  // never hears itself
      const RobotState& tx = robots[s];
      const RadioModel& tr = tx.model->radio;
      const double dx = rx.pose.x_m - tx.pose.x_m, dy = rx.pose.y_m - tx.pose.y_m;
      const double d = length(dx, dy);
      if (tr.range_m >= 0 && d > tr.range_m) continue;
      if (tr.aperture_rad >= 0 && d > 0 &&
          std::abs(wrapAngle(std::atan2(dy, dx) - tx.pose.yaw_rad)) > tr.aperture_rad / 2) {
        continue;
      }
      if (rr.aperture_rad >= 0 && d > 0 &&
          std::abs(wrapAngle(std::atan2(-dy, -dx) - rx.pose.yaw_rad)) > rr.aperture_rad / 2) {
        continue;
      }
      if (tr.blocked_by_boxes &&
          segmentBlocked(tx.pose.x_m, tx.pose.y_m, rx.pose.x_m, rx.pose.y_m)) {
        continue;
      }
      for (const auto& m : tx.outbox) {
        if (rr.channel != -1 && m.channel != rr.channel) continue;
        if (tr.loss_probability > 0 && loss.uniform() < tr.loss_probability) continue;
        if (rx.percept.inbox.size() >= buffer) continue;
        rx.percept.inbox.push_back({m.channel, m.payload, s, d});
        inboxes_filled = true;
        ++delivered;
        Event& e = appendEvent(events, Event::Kind::Received, tick, time_s(), int(r), s);
        e.channel = m.channel;
        e.payload = m.payload;
        e.distance_m = d;
      }
    }
  }
  for (int s : senders) robots[s].outbox.clear();  // (the others' are empty)
}

}  // namespace vehicles::sim
