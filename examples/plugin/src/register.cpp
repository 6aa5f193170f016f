#include "curious/curious.h"

namespace curious {

void registerTypes(vehicles::Registry& types, vehicles::experiment::MetricRegistry& metrics) {
  registerCuriousBehavior(types);
  registerHysteresisArbiter(types);
  registerLightVisitsMetric(metrics);
}

}  // namespace curious
