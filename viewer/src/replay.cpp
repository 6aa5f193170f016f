#include "vehicles/viewer/replay.h"

#include <bit>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "vehicles/core/errors.h"
#include "vehicles/sim/observers.h"

namespace vehicles::viewer {

namespace {

static_assert(std::endian::native == std::endian::little,
              "the replay document's columns are little-endian, written as the memory holds them");

template <class T>
Json column(const std::vector<T>& values) {
  return base64(values.data(), values.size() * sizeof(T));
}

std::vector<double> poses(const sim::SensorGroupModel& g, double sim::SensorPose::*field) {
  std::vector<double> out;
  for (const auto& s : g.sensors) out.push_back(s.*field);
  return out;
}

}  // namespace

int Replay::Names::at(const std::string& name, std::size_t limit, const char* what) {
  const auto it = index.find(name);
  if (it != index.end()) return it->second;
  if (names.size() >= limit) {
    throw std::invalid_argument("more than " + std::to_string(limit) + " distinct " + what);
  }
  index.emplace(name, static_cast<int>(names.size()));
  names.push_back(name);
  return static_cast<int>(names.size() - 1);
}

Replay::Replay(const sim::World& world, std::uint64_t every)
    : def_(world.def()), dt_s_(world.def().dt_s), every_(every ? every : 1) {
  states_.at("", 1, "states");
  std::map<const sim::RobotModel*, int> model_index;
  for (std::size_t i = 0; i < world.robotCount(); ++i) {
    const sim::RobotState& r = world.robot(static_cast<int>(i));
    const auto [it, added] =
        model_index.emplace(r.model.get(), static_cast<int>(model_index.size()));
    if (added) {
      Json sensors = Json::array();
      for (const auto& g : r.model->groups) {
        groups_.at(g.name, 1024, "sensor groups");
        sensors.push_back({{"group", g.name},
                           {"kind", g.kind()},
                           {"size", g.sensors.size()},
                           {"x_m", poses(g, &sim::SensorPose::x_m)},
                           {"y_m", poses(g, &sim::SensorPose::y_m)},
                           {"yaw_rad", poses(g, &sim::SensorPose::yaw_rad)},
                           {"reach_m", g.rayLength_m() * std::cos(g.number("elevation_rad", 0.0))},
                           {"raw_none", g.raw_none},
                           {"raw_full", g.raw_full}});
      }
      models_.push_back(
          {{"name", r.model->name}, {"radius_m", r.model->body_radius_m}, {"sensors", sensors}});
      radius_m_.push_back(r.model->body_radius_m);
    }
    robots_.push_back({it->second, r.model->radio.enabled ? r.model->radio.range_m : 0.0,
                       r.model->lamp ? r.model->lamp->intensity : -1.0});
  }
  // A group's size is the largest of the models that have it.
  readings_.resize(groups_.names.size());
  std::vector<bool> seen(readings_.size(), false);
  for (const Json& m : models_) {
    for (const Json& s : m["sensors"]) {
      const auto g = static_cast<std::size_t>(groups_.index.at(s["group"]));
      Readings& r = readings_[g];
      r.size = std::max(r.size, s["size"].get<std::size_t>());
      const double none = s["raw_none"], full = s["raw_full"];
      if (seen[g] && (none != r.raw_none || full != r.raw_full)) r.one_normalisation = false;
      r.raw_none = none;
      r.raw_full = full;
      seen[g] = true;
    }
  }
}

sim::Pose Replay::pose(std::size_t frame, std::size_t robot) const {
  const std::size_t k = (frame * robots() + robot) * 3;
  return {pose_[k], pose_[k + 1], pose_[k + 2]};
}

const std::string& Replay::state(std::size_t frame, std::size_t robot) const {
  return states_.names[state_[frame * robots() + robot]];
}

double Replay::radius_m(std::size_t robot) const {
  return radius_m_[static_cast<std::size_t>(robots_[robot].model)];
}

void Replay::beginFrame(std::uint64_t tick) {
  if (tick > std::numeric_limits<std::uint32_t>::max()) {
    throw std::invalid_argument("a tick past 2^32 - 1 cannot be replayed");
  }
  if (!ticks_.empty() && tick <= ticks_.back()) {
    throw std::invalid_argument("expected ticks in increasing order, found tick " +
                                std::to_string(tick) + " after " + std::to_string(ticks_.back()));
  }
  ticks_.push_back(static_cast<std::uint32_t>(tick));
  const std::size_t n = robots_.size();
  for (auto& g : readings_) {
    g.value.resize(g.value.size() + n * g.size, std::numeric_limits<float>::quiet_NaN());
    g.raw.resize(g.raw.size() + n * g.size, std::numeric_limits<float>::quiet_NaN());
  }
}

std::uint32_t Replay::slot(std::size_t robot) const {
  return static_cast<std::uint32_t>((ticks_.size() - 1) * robots_.size() + robot);
}

void Replay::addRobot(const sim::Pose& pose, WheelCommand command, const std::string& state,
                      const std::string& winner) {
  pose_.insert(pose_.end(), {static_cast<float>(pose.x_m), static_cast<float>(pose.y_m),
                             static_cast<float>(pose.yaw_rad)});
  command_.insert(command_.end(),
                  {static_cast<float>(command.left), static_cast<float>(command.right)});
  state_.push_back(static_cast<std::uint16_t>(states_.at(state, 65535, "controller states")));
  winner_.push_back(
      static_cast<std::int16_t>(winner.empty() ? -1 : behaviors_.at(winner, 32767, "behaviours")));
  flag_bits_.push_back(0);
}

void Replay::addShare(std::size_t robot, const std::string& behavior, double activation,
                      double share) {
  shares_.push_back({slot(robot),
                     static_cast<std::uint16_t>(behaviors_.at(behavior, 32767, "behaviours")),
                     static_cast<float>(activation), static_cast<float>(share)});
}

void Replay::addReadings(std::size_t robot, const std::string& group, const double* value,
                         const double* raw, std::size_t size) {
  const auto it = groups_.index.find(group);
  if (it == groups_.index.end()) {
    throw std::invalid_argument("robot " + std::to_string(robot) + " has sensor group \"" + group +
                                "\", which its robot model lacks");
  }
  Readings& g = readings_[static_cast<std::size_t>(it->second)];
  if (size > g.size) {
    throw std::invalid_argument("robot " + std::to_string(robot) + "'s group \"" + group +
                                "\" holds more readings than its model's sensors");
  }
  const std::size_t at = slot(robot) * g.size;
  for (std::size_t k = 0; k < size; ++k) {
    g.value[at + k] = static_cast<float>(value[k]);
    g.raw[at + k] = static_cast<float>(raw[k]);
  }
}

void Replay::addFlag(const std::string& flag) {
  const int k = flags_.at(flag, 65535, "flags");
  if (k < 32) flag_bits_.back() |= std::uint32_t{1} << k;
}

void Replay::addMessage(int sender, int channel, const std::string& payload, double distance_m) {
  inbox_sender_.push_back(sender);
  inbox_channel_.push_back(static_cast<std::int16_t>(channel));
  inbox_payload_.push_back(static_cast<std::uint16_t>(payloads_.at(payload, 65535, "payloads")));
  inbox_distance_m_.push_back(static_cast<float>(distance_m));
}

void Replay::endRobot() {
  inbox_offset_.push_back(static_cast<std::uint32_t>(inbox_sender_.size()));
}

void Replay::addEvent(std::uint64_t tick, int robot, std::uint8_t kind, int a, int b) {
  event_tick_.push_back(static_cast<std::uint32_t>(tick));
  event_robot_.push_back(robot);
  event_kind_.push_back(kind);
  event_a_.push_back(a);
  event_b_.push_back(b);
}

void Replay::addFrame(const Json& line) {
  const Json& robots = line.at("robots");
  if (!robots.is_array() || robots.size() != robots_.size()) {
    throw std::invalid_argument("expected \"robots\" to hold " + std::to_string(robots_.size()) +
                                " robots (the world's), found " + describe(robots));
  }
  beginFrame(line.at("tick").get<std::uint64_t>());
  for (std::size_t r = 0; r < robots.size(); ++r) {
    const Json& robot = robots[r];
    addRobot({robot.at("x_m").get<double>(), robot.at("y_m").get<double>(),
              robot.at("yaw_rad").get<double>()},
             {robot.at("left").get<double>(), robot.at("right").get<double>()},
             robot.at("state").get<std::string>(), robot.at("winner").get<std::string>());
    for (const Json& b : robot.at("behaviors")) {
      addShare(r, b.at("name").get<std::string>(), b.at("activation").get<double>(),
               b.at("share").get<double>());
    }
    for (const auto& [name, values] : robot.at("sensors").items()) {
      const auto value = values.at("value").get<std::vector<double>>();
      const auto raw = values.at("raw").get<std::vector<double>>();
      if (raw.size() != value.size()) {
        throw std::invalid_argument("robot " + std::to_string(r) + "'s group \"" + name +
                                    "\" holds as many raw values as normalised ones");
      }
      addReadings(r, name, value.data(), raw.data(), value.size());
    }
    for (const Json& f : robot.at("flags")) addFlag(f.get<std::string>());
    for (const Json& m : robot.at("inbox")) {
      addMessage(m.at("sender").get<int>(), m.at("channel").get<int>(),
                 m.at("payload").get<std::string>(), m.at("distance_m").get<double>());
    }
    endRobot();
  }
  for (const Json& e : line.at("events")) {
    const std::string& kind = e.at("kind").get_ref<const std::string&>();
    const auto tick = e.at("tick").get<std::uint64_t>();
    const int robot = e.at("robot").get<int>();
    if (kind == "state") {
      addEvent(tick, robot, 0, states_.at(e.at("to").get<std::string>(), 65535, "states"),
               states_.at(e.at("from").get<std::string>(), 65535, "states"));
    } else if (kind == "sent") {
      addEvent(tick, robot, 1, payloads_.at(e.at("payload").get<std::string>(), 65535, "payloads"),
               e.at("channel").get<int>());
    } else if (kind == "collision") {
      const std::string& with = e.at("with").get_ref<const std::string&>();
      addEvent(tick, robot, 2,
               with == "robot" ? e.at("other").get<int>()
               : with == "box" ? -2 - e.at("other").get<int>()
                               : -1,
               0);
    }  // (received messages are in the inboxes)
  }
}

void Replay::addFrame(const sim::World& world, const std::vector<sim::Event>& events) {
  beginFrame(world.tick());
  for (std::size_t r = 0; r < robots_.size(); ++r) {
    const sim::RobotState& robot = world.robot(static_cast<int>(r));
    const Controller& controller = robot.controller;
    addRobot(robot.pose, robot.command, controller.state(),
             controller.nodeName(robot.decision.winner));
    for (const Contribution& c : robot.decision.contributions) {
      addShare(r, controller.nodeName(c.behavior), c.activation, c.weight);
    }
    for (const auto& [name, group] : robot.percept.groups) {
      addReadings(r, name.text(), group.value.data(), group.raw.data(), group.size());
    }
    for (const std::string& f : controller.memory().flags.texts()) addFlag(f);
    for (const Message& m : robot.percept.inbox) {
      addMessage(m.sender, m.channel, m.payload.text(), m.distance_m);
    }
    endRobot();
  }
  for (const sim::Event& e : events) {
    switch (e.kind) {
      case sim::Event::Kind::StateChange: {
        const Controller& c = world.robot(e.robot).controller;
        addEvent(e.tick, e.robot, 0, states_.at(c.stateName(e.machine, e.to), 65535, "states"),
                 states_.at(c.stateName(e.machine, e.from), 65535, "states"));
        break;
      }
      case sim::Event::Kind::Sent:
        addEvent(e.tick, e.robot, 1, payloads_.at(e.payload.text(), 65535, "payloads"), e.channel);
        break;
      case sim::Event::Kind::Collision:
        addEvent(e.tick, e.robot, 2, e.other, 0);  // (other: robot, -1 wall, -2 - k box k)
        break;
      case sim::Event::Kind::Received:
        break;  // (in the inboxes)
    }
  }
}

Json Replay::panel(const std::string& label, const Json& source, const Json& record) const {
  const std::size_t slots = frames() * robots();
  const std::size_t nb = behaviors_.names.size();
  std::vector<float> activation(slots * nb, -1.0f), share(slots * nb, -1.0f);
  for (const Share& s : shares_) {
    activation[s.slot * nb + s.behavior] = s.activation;
    share[s.slot * nb + s.behavior] = s.share;
  }
  Json boxes = Json::array(), lights = Json::array(), robots = Json::array(),
       readings = Json::array();
  for (const sim::Box& b : def_.boxes) {
    boxes.push_back({{"x_m", b.x_m},
                     {"y_m", b.y_m},
                     {"yaw_rad", b.yaw_rad},
                     {"size_x_m", b.size_x_m},
                     {"size_y_m", b.size_y_m}});
  }
  for (const sim::Light& l : def_.lights) {
    lights.push_back({{"x_m", l.x_m}, {"y_m", l.y_m}, {"z_m", l.z_m}, {"intensity", l.intensity}});
  }
  for (std::size_t r = 0; r < robots_.size(); ++r) {
    Json robot = {
        {"id", r}, {"model", robots_[r].model}, {"radio_range_m", robots_[r].radio_range_m}};
    if (robots_[r].lamp_intensity >= 0) robot["lamp_intensity"] = robots_[r].lamp_intensity;
    robots.push_back(std::move(robot));
  }
  for (std::size_t g = 0; g < readings_.size(); ++g) {
    const Readings& r = readings_[g];
    Json entry = {{"group", groups_.names[g]}, {"size", r.size}, {"raw", column(r.raw)}};
    if (r.one_normalisation) {
      entry["raw_none"] = r.raw_none;
      entry["raw_full"] = r.raw_full;
    } else {
      entry["value"] = column(r.value);
    }
    readings.push_back(std::move(entry));
  }
  Json document = {{"label", label},
                   {"source", source},
                   {"record", record},
                   {"arena", {{"width_m", def_.width_m}, {"height_m", def_.height_m}}},
                   {"boxes", boxes},
                   {"lights", lights},
                   {"dt_s", dt_s_},
                   {"every", every_},
                   {"models", models_},
                   {"robots", robots},
                   {"states", states_.names},
                   {"behaviors", behaviors_.names},
                   {"groups", groups_.names},
                   {"payloads", payloads_.names},
                   {"flags", flags_.names},
                   {"frames", frames()},
                   {"count", robots_.size()},
                   {"tick", column(ticks_)},
                   {"pose", column(pose_)},
                   {"command", column(command_)},
                   {"state", column(state_)},
                   {"winner", column(winner_)},
                   {"activation", column(activation)},
                   {"share", column(share)},
                   {"readings", readings},
                   {"flag_bits", column(flag_bits_)},
                   {"inbox",
                    {{"offset", column(inbox_offset_)},
                     {"sender", column(inbox_sender_)},
                     {"payload", column(inbox_payload_)},
                     {"channel", column(inbox_channel_)},
                     {"distance_m", column(inbox_distance_m_)}}},
                   {"events",
                    {{"tick", column(event_tick_)},
                     {"robot", column(event_robot_)},
                     {"kind", column(event_kind_)},
                     {"a", column(event_a_)},
                     {"b", column(event_b_)}}}};
  // The floor, when it is not plain white (documents of worlds without one stay as they were).
  const sim::Floor& floor = def_.floor;
  if (floor.grey != 1.0 || !floor.patches.empty()) {
    Json patches = Json::array();
    for (const sim::FloorPatch& p : floor.patches) {
      patches.push_back({{"x_m", p.x_m},
                         {"y_m", p.y_m},
                         {"yaw_rad", p.yaw_rad},
                         {"size_x_m", p.size_x_m},
                         {"size_y_m", p.size_y_m},
                         {"radius_m", p.radius_m},
                         {"grey", p.grey}});
    }
    document["floor"] = {{"grey", floor.grey}, {"patches", patches}};
  }
  return document;
}

void Recorder::onStep(const sim::World& world) {
  for (const sim::Event& e : world.events()) {
    if (e.kind != sim::Event::Kind::Received) pending_.push_back(e);
  }
  if (world.tick() % every_ != 0) return;
  replay_.addFrame(world, pending_);
  pending_.clear();
}

Replay readTrace(std::istream& in, const std::string& file, const sim::World& world) {
  std::string line;
  std::size_t number = 0;
  // (A trace is JSON Lines: errors name the line where a document names a JSON pointer.)
  const auto fail = [&](const std::string& expected, const std::string& found) {
    throw ConfigError(file, "line " + std::to_string(number), expected, found);
  };
  if (!std::getline(in, line)) fail("a trace header line", "an empty file");
  ++number;
  Json header;
  try {
    header = Json::parse(line);
  } catch (const Json::exception&) {
    fail("a trace header line (JSON: write the trace with `vehicles run --trace`)",
         "text that is not JSON");
  }
  if (!header.is_object() || header.value("format", "") != "vehicles-trace") {
    fail(
        "a trace header {\"format\": \"vehicles-trace\", \"version\": 2, ...} (write the trace "
        "with `vehicles run --trace`)",
        describe(header));
  }
  if (header.value("version", Json()) != sim::kTraceVersion) {
    fail("trace format version " + std::to_string(sim::kTraceVersion),
         "version " + header.value("version", Json()).dump());
  }
  if (header.value("robots", Json()) != world.robotCount()) {
    fail("a trace of " + std::to_string(world.robotCount()) + " robots (the world's)",
         header.value("robots", Json()).dump() +
             " robots: is it the trace of this world? (use the --save-world file of the same run)");
  }
  Replay replay(world, header.value("every", std::uint64_t{1}));
  while (std::getline(in, line)) {
    ++number;
    if (line.empty()) continue;
    try {
      replay.addFrame(Json::parse(line));
    } catch (const Json::exception& e) {
      fail("a trace line of format 2", e.what());
    } catch (const std::invalid_argument& e) {
      fail("a trace line of this world", e.what());
    }
  }
  return replay;
}

Json replayDocument(const std::string& title, std::vector<Json> panels) {
  return {{"format", "vehicles-replay"},
          {"version", kReplayVersion},
          {"title", title},
          {"panels", std::move(panels)}};
}

std::string base64(const void* data, std::size_t bytes) {
  static constexpr char kDigits[] =
      "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  const auto* p = static_cast<const unsigned char*>(data);
  std::string out;
  out.reserve((bytes + 2) / 3 * 4);
  std::size_t i = 0;
  for (; i + 3 <= bytes; i += 3) {
    const std::uint32_t v = (std::uint32_t{p[i]} << 16) | (std::uint32_t{p[i + 1]} << 8) | p[i + 2];
    for (int shift : {18, 12, 6, 0}) out.push_back(kDigits[(v >> shift) & 63]);
  }
  if (const std::size_t rest = bytes - i; rest > 0) {
    const std::uint32_t v =
        (std::uint32_t{p[i]} << 16) | (rest == 2 ? std::uint32_t{p[i + 1]} << 8 : 0);
    out.push_back(kDigits[(v >> 18) & 63]);
    out.push_back(kDigits[(v >> 12) & 63]);
    out.push_back(rest == 2 ? kDigits[(v >> 6) & 63] : '=');
    out.push_back('=');
  }
  return out;
}

}  // namespace vehicles::viewer
