// The 2D kinematic world: a rectangular arena with four walls, static oriented boxes, point
// lights and differential-drive robots. One step() runs the phases of docs/architecture.md in
// order:
//   1. deliver the messages sent in the previous tick (radio model);
//   2. sense every robot from a frozen snapshot of the world (parallel, order-free);
//   3. decide: every controller proposes a command and its outgoing messages (parallel);
//   4. integrate differential-drive kinematics (exact arc per step);
//   5. resolve collisions (robots are discs; walls and boxes are static);
//   6. notify observers.
// sense(), decide() and act() (phases 4-6) are public so that tests can inject commands.
#pragma once

#include <array>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "vehicles/core/controller.h"
#include "vehicles/sim/robot_model.h"

namespace vehicles::sim {

struct Pose {
  double x_m = 0.0;
  double y_m = 0.0;
  double yaw_rad = 0.0;  // counter-clockwise from +x

  friend bool operator==(const Pose&, const Pose&) = default;
};

// A static, opaque, immovable box: centre, orientation and size.
struct Box {
  double x_m = 0.0;
  double y_m = 0.0;
  double yaw_rad = 0.0;
  double size_x_m = 0.1;  // along the box's own x axis
  double size_y_m = 0.1;
  double height_m = 0.1;

  friend bool operator==(const Box&, const Box&) = default;
};

// Horizontal distance from a point to a box's footprint (0 inside).
double distanceToBox(double x_m, double y_m, const Box& box);

// A point light (Webots PointLight semantics): irradiance at distance d is
// (ambient + intensity * max(0, cos)) / (a0 + a1 d + a2 d^2).
struct Light {
  double x_m = 0.0;
  double y_m = 0.0;
  double z_m = 0.0;
  double intensity = 1.0;
  std::array<double, 3> attenuation = {1.0, 0.0, 0.0};
  double ambient = 0.0;  // ambientIntensity: added even when occluded or behind the sensor

  friend bool operator==(const Light&, const Light&) = default;
};

// A patch of the floor with its own grey level (reflectance, 0 black to 1 white), which ground
// sensors read: a disc when radius_m > 0, else an oriented rectangle.
struct FloorPatch {
  double x_m = 0.0;  // centre
  double y_m = 0.0;
  double yaw_rad = 0.0;  // rectangle
  double size_x_m = 0.0;
  double size_y_m = 0.0;
  double radius_m = 0.0;  // disc
  double grey = 0.0;

  friend bool operator==(const FloorPatch&, const FloorPatch&) = default;
};

struct Floor {
  double grey = 1.0;                // where no patch lies
  std::vector<FloorPatch> patches;  // a later patch covers an earlier one

  friend bool operator==(const Floor&, const Floor&) = default;
};

struct WorldDef {
  double width_m = 1.0;        // arena spans x in [0, width]
  double height_m = 1.0;       // and y in [0, height]
  double wall_height_m = 0.1;  // rays passing above the walls would miss them
  std::vector<Box> boxes;
  std::vector<Light> lights;
  Floor floor;
  // Irradiance added to every light sensor, unattenuated and never occluded: the ambient of a
  // background light (Webots' TexturedBackgroundLight has ambientIntensity 1, which the R2022b
  // e-puck light table was calibrated for).
  double ambient_irradiance = 0.0;
  double dt_s = 0.032;        // Webots' default basic time step
  std::uint64_t seed = 0;     // keys every random stream (sensor noise, radio loss, wander)
  int threads = 1;            // for sensing and deciding; results do not depend on it
  double tolerance_m = 1e-6;  // largest overlap left after collision resolution
};

// Something that happened in a tick, for the event log: a typed record of indices and numbers.
// Names are looked up only when an event is written (eventToJson): a state change names its
// machine and states by index in the robot's controller (Controller::nodeName, stateName), a
// message its payload by Symbol.
struct Event {
  enum class Kind : std::uint8_t { StateChange, Sent, Received, Collision };
  Kind kind = Kind::Sent;
  int robot = 0;
  int other = -1;   // Sent, StateChange: -1; Received: the sender; Collision: robot id, or -1
                    // wall, -2 - box index for boxes
  int channel = 0;  // Sent / Received
  std::uint64_t tick = 0;
  double time_s = 0.0;
  NodeId machine = kNoNode;      // StateChange: the state machine's node
  std::size_t from = 0, to = 0;  // StateChange: indices of its states
  Symbol payload;                // Sent / Received
  double distance_m = 0.0;       // Received
};

// Where steps' time goes, summed over the steps taken by step() since profiling was turned on
// (World::setProfiling): wall seconds per phase and what the phases did.
struct PhaseProfile {
  std::uint64_t steps = 0;
  double radio_s = 0.0, sensing_s = 0.0, deciding_s = 0.0, kinematics_s = 0.0, collisions_s = 0.0,
         observers_s = 0.0;
  std::uint64_t rays_cast = 0;           // proximity rays cast (a robot with nothing in reach
                                         // casts none)
  std::uint64_t occluder_tests = 0;      // ray-box tests of light sensors against occluders
  std::uint64_t messages_delivered = 0;  // messages put in inboxes
  std::uint64_t collision_passes = 0;    // push-out and separation passes
  double total_s() const {
    return radio_s + sensing_s + deciding_s + kinematics_s + collisions_s + observers_s;
  }
};

class World;

class Observer {
 public:
  virtual ~Observer() = default;
  // Called at the end of every step, after the poses are final.
  virtual void onStep(const World& world) = 0;
};

// One robot's state as the world keeps it.
struct RobotState {
  std::shared_ptr<const RobotModel> model;
  Controller controller;
  Pose pose;
  Percept percept;                      // this tick's percept (after sense())
  Decision decision;                    // this tick's decision (after decide())
  WheelCommand command;                 // the command integrated by act() (decision, or injected)
  std::vector<OutgoingMessage> outbox;  // sent this tick, delivered next tick
  bool in_contact = false;  // touching something after the last step (collision events on change)
};

class World {
 public:
  explicit World(WorldDef def);
  World(World&&) noexcept;
  World& operator=(World&&) noexcept;
  ~World();

  // Adds a robot; returns its id (0, 1, ...). Throws std::invalid_argument when the pose
  // overlaps a wall, a box or another robot, or when the controller reads a sensor group
  // the model lacks (or with another size).
  int addRobot(std::shared_ptr<const RobotModel> model, Pose pose, Controller controller);

  // Changes between steps (world_edits.cpp). Each leaves the world as if it had been built
  // that way; a change it refuses throws std::invalid_argument and changes nothing.
  // A robot's pose: refused when it overlaps a wall, a box or another robot.
  void setPose(int robot, Pose pose);
  // A light's position.
  void moveLight(std::size_t light, double x_m, double y_m, double z_m);
  // A new box (its id is the box count before): refused outside the arena or on a robot.
  std::size_t addBox(Box box);

  void step();  // all phases
  // The phases, for tests: deliver + sense, decide, then act (integrate, collide, notify).
  void sense();
  void decide();
  void act();
  // Replaces robot i's command for the coming act() (call between decide() and act()).
  void setCommand(int robot, WheelCommand command);

  void addObserver(Observer* observer);

  const WorldDef& def() const;
  std::size_t robotCount() const;
  const RobotState& robot(int id) const;
  std::uint64_t tick() const;  // completed steps
  double time_s() const;       // tick * dt
  // Events of the last step (cleared at the start of each step).
  const std::vector<Event>& events() const;

  // Turning profiling on clears the profile; while on, every step() adds to it (the timing
  // costs a clock read per phase).
  void setProfiling(bool on);
  const PhaseProfile& profile() const;

  // Geometry queries (no noise), also used by the sensors.
  // Distance along a horizontal ray from (x, y) in direction yaw to the first wall, box or robot
  // (other than `ignore`) within max_m whose top is above the ray's height at that point;
  // max_m when nothing is hit. The ray starts at height z_m and rises by tan(elevation).
  double castRay(double x_m, double y_m, double yaw_rad, double max_m, double z_m,
                 double elevation_rad, int ignore) const;
  // Whether the straight segment between two points crosses a box.
  bool segmentBlocked(double x0_m, double y0_m, double x1_m, double y1_m) const;

  // The world's state, defined in the simulator's private sources (its built-in sensor types
  // reach it through their SensingContext).
  struct Impl;

 private:
  std::unique_ptr<Impl> impl_;
};

}  // namespace vehicles::sim
