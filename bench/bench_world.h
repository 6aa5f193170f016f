// The simulator benchmark's world (bench/bench_sim.cpp), shared with the allocation test that
// checks this same world: e-pucks with all sensors and the radio running the fear + avoid
// vehicle, 10 robots and 3 boxes per m^2 in a square arena, one light in the middle.
#pragma once

#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>

namespace vehicles::bench {

// The scenario document for `robots` robots; source_dir is the repository root.
inline nlohmann::json benchScenario(int robots, const std::string& source_dir) {
  const double side_m = std::sqrt(robots / 10.0);
  return {{"arena", {{"width_m", side_m}, {"height_m", side_m}}},
          {"ambient_irradiance", 1.0},
          {"seed", 1},
          {"robot", source_dir + "/configs/robots/epuck.json"},
          {"vehicle", source_dir + "/configs/vehicles/fear_avoid.json"},
          {"lights",
           {{{"x_m", side_m / 2},
             {"y_m", side_m / 2},
             {"intensity", 0.02},
             {"attenuation", {0, 0, 1}}}}},
          {"generate",
           {{"robots", robots},
            {"boxes", static_cast<int>(std::lround(0.3 * robots))},
            {"clearance_m", 0.01},
            {"box", {{"size_x_m", 0.1}, {"size_y_m", 0.1}}}}}};
}

// benchScenario with radio traffic: every robot sends one message a tick (a state machine
// around the same controller), heard within 0.5 m (the e-puck model with that range).
inline nlohmann::json radioScenario(int robots, const std::string& source_dir) {
  nlohmann::json scenario = benchScenario(robots, source_dir);
  nlohmann::json model =
      nlohmann::json::parse(std::ifstream(source_dir + "/configs/robots/epuck.json"));
  model["radio"]["range_m"] = 0.5;
  nlohmann::json vehicle =
      nlohmann::json::parse(std::ifstream(source_dir + "/configs/vehicles/fear_avoid.json"));
  nlohmann::json& controller = vehicle["controller"];
  controller["arbiter"] = {
      {"type", "state_machine"},
      {"initial", "talk"},
      {"states", {{"talk", {{"arbiter", controller["arbiter"]}, {"while", {{{"send", "hi"}}}}}}}}};
  scenario["robot"] = model;
  scenario["vehicle"] = vehicle;
  return scenario;
}

}  // namespace vehicles::bench
