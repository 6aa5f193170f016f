// A world as the module holds it: the simulator's world, the events kept for events(), and the
// replay recorded for the page (world_replay.cpp), when asked for.
#pragma once

#include <pybind11/pybind11.h>

#include <memory>
#include <vector>

#include "vehicles/sim/world.h"
#include "vehicles/viewer/replay.h"

namespace vehicles::python {

// Every event of the steps since the last read (a world keeps only its last step's), while
// keep is on (off by default: copying a busy radio's events every step slows a large world
// noticeably; docs/python.md).
struct EventCollector : sim::Observer {
  bool keep = false;
  std::vector<sim::Event> events;
  void onStep(const sim::World& world) override {
    if (keep) events.insert(events.end(), world.events().begin(), world.events().end());
  }
};

struct PyWorld {
  explicit PyWorld(sim::World w) : world(std::move(w)) { world.addObserver(&collector); }
  sim::World world;
  EventCollector collector;
  // Set by record(): the frames of every `every`-th step from then on.
  std::unique_ptr<viewer::Replay> replay;
  std::unique_ptr<viewer::Recorder> recorder;
};

// Adds record(), replay_html() and _repr_html_ (Jupyter shows the replay page inline).
void bindReplay(pybind11::class_<PyWorld>& world);
// Adds set_pose, move_light, add_box, lights and boxes.
void bindEdits(pybind11::class_<PyWorld>& world);

}  // namespace vehicles::python
