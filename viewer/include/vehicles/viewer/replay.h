// The replay of a run: the world's fixed part (arena, boxes, lights, robot models) and one frame
// per traced tick, built from trace lines (format 2), so that the page shows exactly what a
// trace file holds. Written out as a panel of the replay document (docs/replay-format.md).
#pragma once

#include <cstdint>
#include <istream>
#include <map>
#include <string>
#include <vector>

#include "vehicles/sim/world.h"

namespace vehicles::viewer {

// The version of the replay document that replayDocument() writes.
inline constexpr int kReplayVersion = 1;

class Replay {
 public:
  // The fixed part of the world; every = the steps between frames (for the page's clock).
  Replay(const sim::World& world, std::uint64_t every);

  // Adds the frame of one trace line (sim::traceLine()'s JSON, or a parsed line of a trace
  // file). Throws std::invalid_argument naming what does not fit (robot count, a key, a type).
  void addFrame(const Json& line);
  // The same frame from the world itself, for the state after its last step, with the events
  // since the previous frame: what addFrame(sim::traceLine(world, events)) adds (a test holds
  // the two together), without making the trace line.
  void addFrame(const sim::World& world, const std::vector<sim::Event>& events);

  std::size_t frames() const { return ticks_.size(); }
  std::size_t robots() const { return robots_.size(); }
  double dt_s() const { return dt_s_; }
  std::uint64_t tick(std::size_t frame) const { return ticks_[frame]; }
  // Robot r's pose at a frame (stored as float: about 1e-7 m).
  sim::Pose pose(std::size_t frame, std::size_t robot) const;
  // Robot r's controller state at a frame ("" without a state machine).
  const std::string& state(std::size_t frame, std::size_t robot) const;
  // Every state seen, in order of first appearance ("" first).
  const std::vector<std::string>& states() const { return states_.names; }
  const sim::WorldDef& world() const { return def_; }
  double radius_m(std::size_t robot) const;

  // The replay document's panel (docs/replay-format.md); record is the run's record or null.
  Json panel(const std::string& label, const Json& source, const Json& record) const;

 private:
  // Names in order of first appearance, and their indexes.
  struct Names {
    std::vector<std::string> names;
    std::map<std::string, int, std::less<>> index;
    int at(const std::string& name, std::size_t limit, const char* what);
  };
  struct RobotInfo {
    int model = 0;
    double radio_range_m = -1.0;
    double lamp_intensity = -1.0;  // -1: carries no lamp
  };
  struct Share {             // one evaluated behaviour of one robot in one frame
    std::uint32_t slot = 0;  // frame * robots + robot
    std::uint16_t behavior = 0;
    float activation = 0, share = 0;
  };
  struct Readings {  // one sensor group, all frames
    std::size_t size = 0;
    std::vector<float> value, raw;
    // The raw values read with no stimulus and with the strongest, when every model with the
    // group has the same: the page then computes the normalised values from the raw ones (and
    // the document holds no value column: a third smaller for the e-puck).
    double raw_none = 0.0, raw_full = 1.0;
    bool one_normalisation = true;
  };

  // Frame building, shared by the two addFrame()s: beginFrame, then per robot in order
  // addRobot, its shares, readings, flags and messages, and endRobot; then the events.
  void beginFrame(std::uint64_t tick);
  std::uint32_t slot(std::size_t robot) const;  // of the frame begun last
  void addRobot(const sim::Pose& pose, WheelCommand command, const std::string& state,
                const std::string& winner);
  void addShare(std::size_t robot, const std::string& behavior, double activation, double share);
  void addReadings(std::size_t robot, const std::string& group, const double* value,
                   const double* raw, std::size_t size);
  void addFlag(const std::string& flag);
  void addMessage(int sender, int channel, const std::string& payload, double distance_m);
  void endRobot();
  void addEvent(std::uint64_t tick, int robot, std::uint8_t kind, int a, int b);

  sim::WorldDef def_;
  double dt_s_ = 0.0;
  std::uint64_t every_ = 1;
  Json models_ = Json::array();
  std::vector<RobotInfo> robots_;
  std::vector<double> radius_m_;  // per model
  Names states_, behaviors_, groups_, payloads_, flags_;
  std::vector<std::uint32_t> ticks_;
  std::vector<float> pose_, command_;
  std::vector<std::uint16_t> state_;
  std::vector<std::int16_t> winner_;
  std::vector<Share> shares_;
  std::vector<Readings> readings_;  // per group, in groups_ order
  std::vector<std::uint32_t> flag_bits_;
  std::vector<std::uint32_t> inbox_offset_ = {0};
  std::vector<std::int32_t> inbox_sender_;
  std::vector<std::uint16_t> inbox_payload_;
  std::vector<std::int16_t> inbox_channel_;
  std::vector<float> inbox_distance_m_;
  std::vector<std::uint32_t> event_tick_;
  std::vector<std::int32_t> event_robot_, event_a_, event_b_;
  std::vector<std::uint8_t> event_kind_;
};

// An observer that adds a frame to a replay after every `every`-th step, with the events since
// the previous one (as a trace file has them).
class Recorder : public sim::Observer {
 public:
  Recorder(Replay& replay, std::uint64_t every) : replay_(replay), every_(every ? every : 1) {}
  void onStep(const sim::World& world) override;

 private:
  Replay& replay_;
  std::uint64_t every_;
  std::vector<sim::Event> pending_;
};

// Reads a trace file (format 2, from `vehicles run --trace`) of the world's run. Throws
// ConfigError naming the file and line for a trace of another format or version, of another
// number of robots, or with a malformed line.
Replay readTrace(std::istream& in, const std::string& file, const sim::World& world);

// The replay document: {"format": "vehicles-replay", "version", "title", "panels"}.
Json replayDocument(const std::string& title, std::vector<Json> panels);

// The self-contained page (viewer/page/ with the document inlined): no network needed.
std::string replayPage(const Json& document);

// Standard base64 (RFC 4648, with padding) of bytes.
std::string base64(const void* data, std::size_t bytes);

}  // namespace vehicles::viewer
