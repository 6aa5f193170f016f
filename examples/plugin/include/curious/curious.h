// The "curious" plug-in's types, for the plug-in entry point (src/plugin.cpp) and for unit tests,
// which register them into registries of their own without the plug-in machinery:
//
//   vehicles::Registry types = vehicles::builtinRegistry();
//   vehicles::experiment::MetricRegistry metrics;
//   curious::registerTypes(types, metrics);
//
//   curious      behaviour: approaches a light (Braitenberg's love wiring), loses interest with
//                the time it spends close to it, wanders off and comes back once it recovers
//   hysteresis   arbiter: winner-take-all that keeps its winner for at least hold_s seconds
//                unless the winner becomes inactive
//   light_visits metric: visits per robot to a disc around the first light, and the share of
//                time spent in it
#pragma once

namespace vehicles {
class Registry;
namespace experiment {
class MetricRegistry;
}
}  // namespace vehicles

namespace curious {

// Registers the behaviour and the arbiter into types and the metric into metrics; throws
// std::logic_error when a name is taken.
void registerTypes(vehicles::Registry& types, vehicles::experiment::MetricRegistry& metrics);

void registerCuriousBehavior(vehicles::Registry& types);
void registerHysteresisArbiter(vehicles::Registry& types);
void registerLightVisitsMetric(vehicles::experiment::MetricRegistry& metrics);

}  // namespace curious
