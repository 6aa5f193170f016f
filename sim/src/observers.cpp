#include "vehicles/sim/observers.h"

namespace vehicles::sim {

Json eventToJson(const World& world, const Event& e) {
  Json j = {{"tick", e.tick}, {"time_s", e.time_s}, {"robot", e.robot}};
  switch (e.kind) {
    case Event::Kind::StateChange: {
      const Controller& c = world.robot(e.robot).controller;
      j["kind"] = "state";
      j["machine"] = c.nodeName(e.machine);
      j["from"] = c.stateName(e.machine, e.from);
      j["to"] = c.stateName(e.machine, e.to);
      break;
    }
    case Event::Kind::Sent:
      j["kind"] = "sent";
      j["channel"] = e.channel;
      j["payload"] = e.payload.text();
      break;
    case Event::Kind::Received:
      j["kind"] = "received";
      j["sender"] = e.other;
      j["channel"] = e.channel;
      j["payload"] = e.payload.text();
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
  for (const Event& e : world.events()) out_ << eventToJson(world, e).dump() << '\n';
}

Json traceHeader(const World& world, std::uint64_t every) {
  return {{"format", "vehicles-trace"}, {"version", kTraceVersion}, {"every", every},
          {"dt_s", world.def().dt_s},   {"seed", world.def().seed}, {"robots", world.robotCount()}};
}

Json traceRobot(const World& world, int id) {
  const RobotState& r = world.robot(id);
  Json behaviors = Json::array();
  for (const auto& c : r.decision.contributions) {
    behaviors.push_back({{"name", r.controller.nodeName(c.behavior)},
                         {"activation", c.activation},
                         {"share", c.weight}});
  }
  Json sensors = Json::object();
  for (const auto& [name, group] : r.percept.groups) {
    sensors[name.text()] = {{"value", std::vector<double>(group.value.begin(), group.value.end())},
                            {"raw", std::vector<double>(group.raw.begin(), group.raw.end())}};
  }
  Json inbox = Json::array();
  for (const Message& m : r.percept.inbox) {
    inbox.push_back({{"sender", m.sender},
                     {"channel", m.channel},
                     {"payload", m.payload.text()},
                     {"distance_m", m.distance_m}});
  }
  Json sent = Json::array();
  for (const OutgoingMessage& m : r.outbox) {
    sent.push_back({{"channel", m.channel}, {"payload", m.payload.text()}});
  }
  return {{"id", id},
          {"x_m", r.pose.x_m},
          {"y_m", r.pose.y_m},
          {"yaw_rad", r.pose.yaw_rad},
          {"left", r.command.left},
          {"right", r.command.right},
          {"state", r.controller.state()},
          {"winner", r.controller.nodeName(r.decision.winner)},
          {"behaviors", behaviors},
          {"sensors", sensors},
          {"inbox", inbox},
          {"sent", sent},
          {"flags", r.controller.memory().flags.texts()}};
}

Json traceLine(const World& world, const std::vector<Event>& events) {
  Json robots = Json::array();
  for (std::size_t i = 0; i < world.robotCount(); ++i) {
    robots.push_back(traceRobot(world, static_cast<int>(i)));
  }
  Json logged = Json::array();
  for (const Event& e : events) logged.push_back(eventToJson(world, e));
  return {
      {"tick", world.tick()}, {"time_s", world.time_s()}, {"robots", robots}, {"events", logged}};
}

TraceWriter::TraceWriter(std::ostream& out, const World& world, std::uint64_t every)
    : out_(out), every_(every ? every : 1) {
  out_ << traceHeader(world, every_).dump() << '\n';
}

void TraceWriter::onStep(const World& world) {
  for (const Event& e : world.events()) {
    if (e.kind != Event::Kind::Received) pending_.push_back(e);
  }
  // The world's tick counts completed steps; trace the state after every k-th one.
  if (world.tick() % every_ != 0) return;
  out_ << traceLine(world, pending_).dump() << '\n';
  pending_.clear();
}

}  // namespace vehicles::sim
