#include "vehicles/sim/observers.h"

namespace vehicles::sim {

Json eventToJson(const Event& e) {
  Json j = {{"tick", e.tick}, {"time_s", e.time_s}, {"robot", e.robot}};
  switch (e.kind) {
    case Event::Kind::StateChange:
      j["kind"] = "state";
      j["machine"] = e.machine;
      j["from"] = e.from;
      j["to"] = e.to;
      break;
    case Event::Kind::Sent:
      j["kind"] = "sent";
      j["channel"] = e.channel;
      j["payload"] = e.payload;
      break;
    case Event::Kind::Received:
      j["kind"] = "received";
      j["sender"] = e.other;
      j["channel"] = e.channel;
      j["payload"] = e.payload;
      j["distance_m"] = e.distance_m;
      break;
    case Event::Kind::Collision:
      j["kind"] = "collision";
      if (e.other >= 0) {
        j["with"] = "robot";
        j["other"] = e.other;
      } else if (e.other == -1) {
        j["with"] = "wall";
      } else {
        j["with"] = "box";
        j["other"] = -2 - e.other;
      }
      break;
  }
  return j;
}

void EventLogWriter::onStep(const World& world) {
  for (const Event& e : world.events()) out_ << eventToJson(e).dump() << '\n';
}

void TraceWriter::onStep(const World& world) {
  // The world's tick counts completed steps; trace the state after every k-th one.
  if (world.tick() % every_ != 0) return;
  Json robots = Json::array();
  for (std::size_t i = 0; i < world.robotCount(); ++i) {
    const RobotState& r = world.robot(static_cast<int>(i));
    Json shares = Json::object(), suppressed = Json::array();
    for (const auto& c : r.decision.contributions) {
      if (c.activation > 0) shares[c.behavior] = c.weight;
      if (c.activation > 0 && c.weight == 0) suppressed.push_back(c.behavior);
    }
    robots.push_back({{"id", i},
                      {"x_m", r.pose.x_m},
                      {"y_m", r.pose.y_m},
                      {"yaw_rad", r.pose.yaw_rad},
                      {"left", r.command.left},
                      {"right", r.command.right},
                      {"state", r.controller.state()},
                      {"winner", r.decision.winner},
                      {"contributions", shares},
                      {"suppressed", suppressed}});
  }
  out_ << Json{{"tick", world.tick()}, {"time_s", world.time_s()}, {"robots", robots}}.dump()
       << '\n';
}

}  // namespace vehicles::sim
