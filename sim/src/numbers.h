// Constants shared by the simulator's sources (private to vehicles::sim).
#pragma once

#include <limits>
#include <numbers>

namespace vehicles::sim::detail {

inline constexpr double kPi = std::numbers::pi;
inline constexpr double kInf = std::numeric_limits<double>::infinity();

}  // namespace vehicles::sim::detail
