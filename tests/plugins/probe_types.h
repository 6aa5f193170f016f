#pragma once

#include "vehicles/plugin.h"

// Registers probe_spin, probe_first, probe_always, probe_mark, probe_constant and probe_ticks.
void registerProbeTypes(vehicles::PluginHost& host);
