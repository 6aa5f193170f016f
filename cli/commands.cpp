#include "commands.h"

#include <fmt/format.h>

#include <charconv>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <new>
#include <ostream>
#include <set>

#include "vehicles/core/controller.h"
#include "vehicles/core/errors.h"
#include "vehicles/core/script.h"
#include "vehicles/experiment/documents.h"
#include "vehicles/experiment/files.h"
#include "vehicles/experiment/metric.h"
#include "vehicles/experiment/progress.h"
#include "vehicles/sim/documents.h"
#include "vehicles/sim/observers.h"
#include "vehicles/sim/scenario.h"

namespace vehicles::cli {

std::optional<std::uint64_t> parseUnsigned(std::string_view text) {
  std::uint64_t value = 0;
  const char* end = text.data() + text.size();
  const auto [stop, error] = std::from_chars(text.data(), end, value);
  if (error != std::errc() || stop != end) return std::nullopt;
  return value;
}

std::optional<double> parseFinite(std::string_view text) {
  double value = 0.0;
  const char* end = text.data() + text.size();
  const auto [stop, error] = std::from_chars(text.data(), end, value);
  if (error != std::errc() || stop != end || !std::isfinite(value)) return std::nullopt;
  return value;
}

const char* errorText(const std::exception& error) {
  if (dynamic_cast<const std::bad_alloc*>(&error) == nullptr) return error.what();
  return "out of memory (std::bad_alloc): this machine could not give what the world or sweep "
         "needs; lower the robots, the radio traffic (a robot model's radio \"buffer_size\"), "
         "--jobs, or the scenario's \"memory_budget_mb\" so that it is refused beforehand";
}

namespace {

// Whether a and b name one file: the same existing file, or (for files not written yet) the
// same path once made absolute and normal; "-" (standard output) is one file, and a character
// device none (any number may write it).
bool sameFile(const std::string& a, const std::string& b) {
  namespace fs = std::filesystem;
  std::error_code error;
  if (a == "-" || b == "-") return a == b;  // (standard output)
  // A character device takes any number of writers (--trace /dev/null --events /dev/null).
  if (fs::is_character_file(a, error)) return false;
  if (fs::exists(a, error) && fs::exists(b, error)) return fs::equivalent(a, b, error);
  return fs::weakly_canonical(fs::absolute(a), error) ==
         fs::weakly_canonical(fs::absolute(b), error);
}

}  // namespace

std::string sameFileConflict(const std::vector<NamedPath>& outputs,
                             const std::vector<NamedPath>& inputs) {
  for (std::size_t i = 0; i < outputs.size(); ++i) {
    if (outputs[i].path.empty()) continue;
    for (const NamedPath& in : inputs) {
      if (!in.path.empty() && sameFile(outputs[i].path, in.path)) {
        return fmt::format("{} {} is the {} file: writing it would replace it", outputs[i].name,
                           outputs[i].path, in.name);
      }
    }
    for (std::size_t j = 0; j < i; ++j) {
      if (!outputs[j].path.empty() && sameFile(outputs[i].path, outputs[j].path)) {
        return fmt::format("{} and {} name one file ({}): give each its own", outputs[j].name,
                           outputs[i].name, outputs[i].path);
      }
    }
  }
  return {};
}

int validate(const Registry& registry, const std::vector<std::string>& files,
             const std::string& robot_model, std::ostream& out, std::ostream& err) {
  int code = 0;
  for (const auto& file : files) {
    try {
      // (the kind first: written in one chain, "FILE: ok (" reached out before a throw)
      std::vector<ConfigWarning> warnings;
      const std::string kind = experiment::validateAnyFile(
          file, registry, experiment::metricTypes(), robot_model, &warnings);
      out << file << ": ok (" << kind << ")\n";
      for (const ConfigWarning& w : warnings) err << w.text() << "\n";
    } catch (const ConfigError& e) {
      err << e.what() << "\n";
      code = 1;
    } catch (const std::exception& e) {
      err << file << ": " << errorText(e) << "\n";
      code = 1;
    }
  }
  return code;
}

int schema(const Registry& registry, std::ostream& out) {
  out << experiment::fullSchema(registry).dump(2) << "\n";
  return 0;
}

std::vector<NamedPath> scenarioInputs(const std::string& path, const sim::Scenario& scenario) {
  std::vector<NamedPath> inputs = {{"SCENARIO", path}};
  std::set<std::string> read;  // (robots mostly share their files)
  for (const sim::RobotSpec& robot : scenario.robots) {
    if (read.insert(robot.model).second) inputs.push_back({"robot model", robot.model});
    if (read.insert(robot.vehicle).second) inputs.push_back({"vehicle", robot.vehicle});
  }
  return inputs;
}

void stepWorld(sim::World& world, std::uint64_t steps, bool progress, std::ostream& err) {
  experiment::ProgressLine line(err, progress, "steps", steps, 0, 1.0);
  for (std::uint64_t k = 0; k < steps; ++k) {
    world.step();
    if ((k & 63) == 63) line.update(k + 1);
  }
  line.finish(steps);
}

namespace {

// The table `run --profile` prints: each phase's wall time, its share and its time per
// robot-step, then what the phases did per step.
std::string profileText(const sim::PhaseProfile& p, std::size_t robots) {
  const double total = p.total_s();
  const double robot_steps = static_cast<double>(p.steps) * static_cast<double>(robots);
  std::string text = fmt::format("profile: {} steps of {} robots\n{:<16} {:>10} {:>7} {:>15}\n",
                                 p.steps, robots, "phase", "wall s", "share", "ns/robot-step");
  const std::pair<const char*, double> phases[] = {{"radio delivery", p.radio_s},
                                                   {"sensing", p.sensing_s},
                                                   {"deciding", p.deciding_s},
                                                   {"kinematics", p.kinematics_s},
                                                   {"collisions", p.collisions_s},
                                                   {"observers", p.observers_s},
                                                   {"step", total}};
  for (const auto& [name, seconds] : phases) {
    text += fmt::format("{:<16} {:>10.4f} {:>6.1f}% {:>15.0f}\n", name, seconds,
                        total > 0 ? 100 * seconds / total : 0.0,
                        robot_steps > 0 ? 1e9 * seconds / robot_steps : 0.0);
  }
  const double steps = p.steps > 0 ? static_cast<double>(p.steps) : 1.0;
  text += fmt::format(
      "per step: {:.1f} proximity rays cast, {:.1f} occluder tests, {:.1f} messages delivered, "
      "{:.2f} collision passes\n",
      static_cast<double>(p.rays_cast) / steps, static_cast<double>(p.occluder_tests) / steps,
      static_cast<double>(p.messages_delivered) / steps,
      static_cast<double>(p.collision_passes) / steps);
  return text;
}

}  // namespace

int run(const Registry& registry, const RunOptions& options, std::ostream& out, std::ostream& err) {
  try {
    sim::Scenario scenario = sim::loadScenario(options.scenario, options.seed, options.duration_s);
    // No output may replace the scenario, a file it reads, or another output.
    const std::string conflict = sameFileConflict({{"--trace", options.trace_file},
                                                   {"--events", options.events_file},
                                                   {"--save-world", options.save_world}},
                                                  scenarioInputs(options.scenario, scenario));
    if (!conflict.empty()) {
      err << "vehicles run: " << conflict << "\n";
      return 2;
    }
    if (options.threads > 0) scenario.world.threads = options.threads;
    sim::World world = sim::buildWorld(scenario, registry);
    for (const ConfigWarning& w : sim::scenarioWarnings(scenario, registry)) {
      err << w.text() << "\n";
    }
    if (!options.save_world.empty()) {
      experiment::OutputFile saved(options.save_world);
      const auto dir = std::filesystem::absolute(options.save_world).parent_path().string();
      saved.stream() << sim::scenarioToJson(scenario, dir).dump(1) << "\n";
      saved.commit();
    }
    experiment::OutputFile trace(options.trace_file), events(options.events_file);
    sim::TraceWriter trace_writer(trace.stream(), world, options.trace_every);
    sim::EventLogWriter event_writer(events.stream());
    if (trace.enabled()) world.addObserver(&trace_writer);
    if (events.enabled()) world.addObserver(&event_writer);
    std::vector<int> collisions(world.robotCount(), 0);
    struct Counter : sim::Observer {
      std::vector<int>& counts;
      explicit Counter(std::vector<int>& c) : counts(c) {}
      void onStep(const sim::World& w) override {
        for (const auto& e : w.events()) {
          if (e.kind == sim::Event::Kind::Collision) ++counts[static_cast<std::size_t>(e.robot)];
        }
      }
    } counter(collisions);
    world.addObserver(&counter);

    const auto steps =
        static_cast<std::uint64_t>(std::llround(scenario.duration_s / scenario.world.dt_s));
    world.setProfiling(options.profile);
    const auto start = std::chrono::steady_clock::now();
    stepWorld(world, steps, options.progress, err);
    const double wall_s =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    trace.commit();
    events.commit();
    // With an output on standard output ("-"), the summary goes to stderr.
    const bool piped =
        options.trace_file == "-" || options.events_file == "-" || options.save_world == "-";
    std::ostream& report = piped ? err : out;

    report << fmt::format("scenario {} (seed {})\n", options.scenario, scenario.world.seed);
    report << fmt::format(
        "steps {}  simulated {:.3f} s  wall {:.3f} s  real-time factor {:.0f}x  "
        "({:.0f} robot-steps/s)\n",
        steps, world.time_s(), wall_s, wall_s > 0 ? world.time_s() / wall_s : 0.0,
        wall_s > 0 ? static_cast<double>(steps * world.robotCount()) / wall_s : 0.0);
    report << fmt::format("{:>5} {:>8} {:>8} {:>8}  {:<10} {:<14} {:>10}\n", "robot", "x_m", "y_m",
                          "yaw_rad", "state", "winner", "collisions");
    for (std::size_t i = 0; i < world.robotCount(); ++i) {
      const auto& r = world.robot(static_cast<int>(i));
      const std::string state = r.controller.state();
      report << fmt::format(
          "{:>5} {:>8.3f} {:>8.3f} {:>8.3f}  {:<10} {:<14} {:>10}\n", i, r.pose.x_m, r.pose.y_m,
          r.pose.yaw_rad, state.empty() ? "-" : state,
          r.decision.winner == kNoNode ? "-" : r.controller.nodeName(r.decision.winner),
          collisions[i]);
    }
    if (options.profile) report << profileText(world.profile(), world.robotCount());
    return 0;
  } catch (const ConfigError& e) {
    err << e.what() << "\n";
    return 1;
  } catch (const PerceptError& e) {
    err << "error: " << e.what() << "\n";
    return 1;
  } catch (const std::exception& e) {
    err << "error: " << errorText(e) << "\n";
    return 1;
  }
}

int decide(const Registry& registry, const std::string& file, const std::string& script,
           bool as_json, std::ostream& out, std::ostream& err) {
  try {
    Controller controller = controllerFromDocument(loadJsonFile(file), registry, file);
    const std::vector<Percept> percepts = perceptsFromScript(loadJsonFile(script), script);
    // Fail before the first tick when the script lacks a group the controller reads.
    for (const auto& group : controller.sensorGroups()) {
      if (percepts.empty() || percepts.front().hasGroup(Symbol(group))) continue;
      throw ConfigError(script, "/groups",
                        "the sensor group \"" + group + "\" that " + file + " reads",
                        "no such group");
    }
    const auto name = [&](NodeId node) -> const std::string& { return controller.nodeName(node); };
    const auto from = [&](const StateChange& s) -> const std::string& {
      return controller.stateName(s.machine, s.from);
    };
    const auto to = [&](const StateChange& s) -> const std::string& {
      return controller.stateName(s.machine, s.to);
    };
    for (const Percept& p : percepts) {
      const Decision d = controller.step(p);
      if (as_json) {
        Json shares = Json::array();
        for (const auto& c : d.contributions) {
          shares.push_back(
              {{"behavior", name(c.behavior)}, {"activation", c.activation}, {"weight", c.weight}});
        }
        Json sent = Json::array();
        for (const auto& m : d.outbox)
          sent.push_back({{"channel", m.channel}, {"payload", m.payload.text()}});
        Json changes = Json::array();
        for (const auto& s : d.state_changes) {
          changes.push_back({{"machine", name(s.machine)}, {"from", from(s)}, {"to", to(s)}});
        }
        out << Json{{"tick", p.tick},
                    {"time_s", p.time_s},
                    {"state", controller.state()},
                    {"left", d.command.left},
                    {"right", d.command.right},
                    {"activation", d.activation},
                    {"winner", name(d.winner)},
                    {"contributions", shares},
                    {"sent", sent},
                    {"transitions", changes}}
                   .dump()
            << "\n";
        continue;
      }
      std::string line = fmt::format("t={:7.3f}s  {:<8} cmd=({:+.3f}, {:+.3f})  winner={:<10}",
                                     p.time_s, controller.state(), d.command.left, d.command.right,
                                     d.winner == kNoNode ? "-" : name(d.winner));
      std::string shares;
      for (const auto& c : d.contributions) {
        if (c.activation <= 0.0) continue;
        shares +=
            fmt::format("{}{} {:.2f}", shares.empty() ? "" : ", ", name(c.behavior), c.weight);
      }
      line += " [" + shares + "]";
      for (const auto& s : d.state_changes) line += fmt::format("  {} -> {}", from(s), to(s));
      for (const auto& m : d.outbox) line += fmt::format("  send \"{}\"", m.payload.text());
      out << line << "\n";
    }
    return 0;
  } catch (const ConfigError& e) {
    err << e.what() << "\n";
    return 1;
  } catch (const PerceptError& e) {
    err << "error: " << e.what() << "\n";
    return 1;
  }
}

}  // namespace vehicles::cli
