// The vocabulary every module shares: what a robot senses, what a behaviour proposes, what a
// controller commands and what the radio carries. No simulator types here.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <initializer_list>
#include <iterator>
#include <map>
#include <string>
#include <string_view>
#include <vector>

namespace vehicles {

// Wheel speeds as fractions of the robot's maximum wheel speed, each in [-1, 1].
struct WheelCommand {
  double left = 0.0;   // fraction of max wheel speed, [-1, 1]
  double right = 0.0;  // fraction of max wheel speed, [-1, 1]

  friend bool operator==(const WheelCommand&, const WheelCommand&) = default;
};

// The command with both wheels clamped to [-1, 1] (NaN becomes 0). Inline: every behaviour and
// arbiter calls it each tick.
inline WheelCommand clamped(WheelCommand command) {
  const auto unit = [](double v) { return std::isnan(v) ? 0.0 : std::clamp(v, -1.0, 1.0); };
  return {unit(command.left), unit(command.right)};
}

// What a behaviour (or a nested arbiter) wants: a command and how strongly it wants it.
// activation is in [0, 1]; 0 means "nothing to say" and the command is then ignored.
struct Proposal {
  WheelCommand command;
  double activation = 0.0;  // [0, 1]

  bool active() const { return activation > 0.0; }
  friend bool operator==(const Proposal&, const Proposal&) = default;
};

// A radio message as received: channel, payload, who sent it and from how far.
struct Message {
  int channel = 1;
  std::string payload;
  int sender = -1;          // robot id of the emitter
  double distance_m = 0.0;  // emitter-receiver distance at delivery (start of the next tick), m

  friend bool operator==(const Message&, const Message&) = default;
};

// A message a controller wants to send this tick (the radio model adds sender and distance).
struct OutgoingMessage {
  int channel = 1;
  std::string payload;

  friend bool operator==(const OutgoingMessage&, const OutgoingMessage&) = default;
};

// One double per sensor of a group (its readings, or where the sensors sit), read, assigned
// and resized as a std::vector<double> would be. A host may lend it storage (lend): the
// simulator keeps all of a robot's per-sensor values in one line-aligned run, the robots in
// order, which sensing writes and deciding reads in a row (faster than a vector per list
// scattered over the heap: docs/performance.md). Lent
// storage stays in use while the size stays the same: assigning values of that size copies
// them into it, and moving moves the loan. A copy, and values resized, own their values.
// (Lent storage is never read or freed when the values are destroyed.)
class PerSensor {
 public:
  PerSensor() = default;
  PerSensor(std::initializer_list<double> values) : own_(values) { point(); }
  PerSensor(std::vector<double> values) : own_(std::move(values)) { point(); }
  PerSensor(const PerSensor& other) : own_(other.begin(), other.end()) { point(); }
  PerSensor(PerSensor&& other) noexcept { take(other); }
  PerSensor& operator=(const PerSensor& other) {
    if (&other != this) assign(other.begin(), other.end());
    return *this;
  }
  PerSensor& operator=(PerSensor&& other) noexcept {
    if (&other == this) return *this;
    if (lent() && other.size() == size()) {
      std::copy(other.begin(), other.end(), data_);  // (keeps the loan: the host reads it there)
      return *this;
    }
    take(other);
    return *this;
  }
  PerSensor& operator=(std::initializer_list<double> values) {
    assign(values.begin(), values.end());
    return *this;
  }
  PerSensor& operator=(const std::vector<double>& values) {
    assign(values.begin(), values.end());
    return *this;
  }

  std::size_t size() const { return size_; }
  bool empty() const { return size_ == 0; }
  double* data() { return data_; }
  const double* data() const { return data_; }
  double& operator[](std::size_t i) { return data_[i]; }
  double operator[](std::size_t i) const { return data_[i]; }
  double* begin() { return data_; }
  double* end() { return data_ + size_; }
  const double* begin() const { return data_; }
  const double* end() const { return data_ + size_; }
  double front() const { return data_[0]; }
  double back() const { return data_[size_ - 1]; }
  std::vector<double> vector() const { return {begin(), end()}; }

  void assign(std::size_t n, double x) {
    if (lent() && n == size_) {
      std::fill(begin(), end(), x);
      return;
    }
    own_.assign(n, x);
    point();
  }
  template <class It>
  void assign(It first, It last) {
    if (lent() && static_cast<std::size_t>(std::distance(first, last)) == size_) {
      std::copy(first, last, data_);
      return;
    }
    own_.assign(first, last);
    point();
  }
  void resize(std::size_t n, double x = 0.0) {
    if (n == size_) return;
    unlend();
    own_.resize(n, x);
    point();
  }
  void clear() { resize(0); }
  void push_back(double x) {
    unlend();
    own_.push_back(x);
    point();
  }

  // Moves the values into storage (room for size() doubles), which then holds them until the
  // size changes; the caller keeps storage alive as long as these readings or any they are
  // moved into.
  void lend(double* storage) {
    std::copy(begin(), end(), storage);
    data_ = storage;
    own_ = {};
  }
  bool lent() const { return size_ > 0 && data_ != own_.data(); }

  friend bool operator==(const PerSensor& a, const PerSensor& b) {
    return std::equal(a.begin(), a.end(), b.begin(), b.end());
  }

 private:
  void point() {
    data_ = own_.data();
    size_ = own_.size();
  }
  void unlend() {
    if (lent()) {
      own_.assign(begin(), end());
      point();
    }
  }
  void take(PerSensor& other) {
    const bool was_lent = other.lent();
    own_ = std::move(other.own_);
    data_ = was_lent ? other.data_ : own_.data();
    size_ = other.size_;
    other.own_ = {};
    other.data_ = nullptr;
    other.size_ = 0;
  }

  // (the fields a reader needs first)
  double* data_ = nullptr;
  std::size_t size_ = 0;
  std::vector<double> own_;  // the values, unless lent storage holds them
};

// One named group of identical sensors (e.g. the eight IR proximity sensors). All lists have
// the group's size. value is normalised to [0, 1] (0 nothing, 1 strongest stimulus); raw is the
// lookup-table output beside it. The poses say where each sensor sits: y_m > 0 is the robot's
// left side, yaw_rad is the sensor axis counter-clockwise from the robot's forward x axis.
struct SensorGroup {
  PerSensor value;    // normalised, [0, 1]
  PerSensor raw;      // lookup-table units (e.g. 0..4095 for the e-puck)
  PerSensor x_m;      // sensor position, robot frame, m
  PerSensor y_m;      // sensor position, robot frame, m (y > 0 is left)
  PerSensor yaw_rad;  // sensor axis, robot frame, rad

  std::size_t size() const { return value.size(); }
};

// Everything a controller may know in one tick.
struct Percept {
  std::map<std::string, SensorGroup, std::less<>> groups;
  std::vector<Message> inbox;  // messages delivered this tick
  double time_s = 0.0;         // simulated time, s
  std::uint64_t tick = 0;      // index of this control step, from 0
  int robot_id = 0;
  std::uint64_t seed = 0;  // run seed; behaviours key their random streams on it

  // The named group, or throws PerceptError naming the group and the ones present.
  const SensorGroup& group(std::string_view name) const;
  bool hasGroup(std::string_view name) const { return groups.find(name) != groups.end(); }
};

}  // namespace vehicles
