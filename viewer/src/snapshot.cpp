#include "vehicles/viewer/snapshot.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <stdexcept>

#include "vehicles/core/xml.h"

namespace vehicles::viewer {

namespace {

// State fills, in an order of clearly different lightness so that neighbours stay apart in
// grey (Okabe & Ito's colour-blind-safe palette), by the state's index among the named states.
constexpr const char* kFills[] = {"#0072B2", "#E69F00", "#009E73", "#D55E00",
                                  "#56B4E9", "#CC79A7", "#F0E442", "#000000"};
// Trail dash patterns per state (in pixels), so that trails are told apart without colour.
constexpr const char* kDashes[] = {"", "6 3", "2 2", "8 2 2 2", "1 3", "10 4", "4 1", "3 6"};

const char* fill(std::size_t state) { return kFills[state % std::size(kFills)]; }
const char* dash(std::size_t state) { return kDashes[state % std::size(kDashes)]; }

// A state's index among the named ones: the replay's states list "" (no state machine) first,
// which only robots without a state machine have.
std::size_t named(const std::vector<std::string>& states, const std::string& state) {
  const auto s =
      static_cast<std::size_t>(std::find(states.begin(), states.end(), state) - states.begin());
  return s > 0 ? s - 1 : 0;
}

// A hatch pattern of lines `step` apart (in the user space of the element that uses it).
std::string hatch(const char* id, double step, double line) {
  return fmt::format(
      "<pattern id=\"{0}\" width=\"{1:.6f}\" height=\"{1:.6f}\" patternUnits=\"userSpaceOnUse\" "
      "patternTransform=\"rotate(45)\"><rect width=\"{1:.6f}\" height=\"{1:.6f}\" "
      "fill=\"#d9d9d9\"/><line x1=\"0\" y1=\"0\" x2=\"0\" y2=\"{1:.6f}\" stroke=\"#555\" "
      "stroke-width=\"{2:.6f}\"/></pattern>\n",
      id, step, line);
}

// The longest of 1, 2 and 5 times a power of ten that fits in `at_most`.
double niceLength(double at_most) {
  const double base = std::pow(10.0, std::floor(std::log10(at_most)));
  for (double m : {5.0, 2.0, 1.0}) {
    if (m * base <= at_most) return m * base;
  }
  return base;
}

}  // namespace

std::string snapshotSvg(const Replay& replay, const SnapshotDef& def) {
  if (def.frame >= replay.frames() || def.trail_from > def.frame) {
    throw std::invalid_argument("a snapshot needs trail_from <= frame < the replay's frames");
  }
  const sim::WorldDef& w = replay.world();
  const double scale = def.width_px / w.width_m;  // px per m
  const double margin = 24.0, top = def.title.empty() ? margin : margin + 22.0;
  const double arena_w = w.width_m * scale, arena_h = w.height_m * scale;
  const double legend_x = margin + arena_w + 24.0;
  const double width = legend_x + 190.0, height = top + arena_h + 56.0;
  const auto& states = replay.states();

  std::string svg = fmt::format(
      "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n"
      "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"{0:.0f}\" height=\"{1:.0f}\" "
      "viewBox=\"0 0 {0:.0f} {1:.0f}\" font-family=\"sans-serif\" font-size=\"13\">\n"
      "<defs>\n{2}{3}"
      "<radialGradient id=\"glow\"><stop offset=\"0\" stop-color=\"#ffd21f\" "
      "stop-opacity=\"0.9\"/><stop offset=\"1\" stop-color=\"#ffd21f\" stop-opacity=\"0\"/>"
      "</radialGradient>\n"
      "</defs>\n"
      "<rect width=\"100%\" height=\"100%\" fill=\"#ffffff\"/>\n",
      width, height, hatch("hatch", 6.0 / scale, 1.5 / scale), hatch("hatch-px", 6.0, 1.5));
  if (!def.title.empty()) {
    svg += fmt::format("<text x=\"{}\" y=\"{}\" font-size=\"15\" font-weight=\"bold\">{}</text>\n",
                       margin, margin + 6, escapeXml(def.title));
  }
  // The world, in metres with y up.
  svg +=
      fmt::format("<g id=\"world\" transform=\"translate({:.3f} {:.3f}) scale({:.6f} {:.6f})\">\n",
                  margin, top + arena_h, scale, -scale);
  svg += fmt::format(
      "<rect class=\"arena\" x=\"0\" y=\"0\" width=\"{}\" height=\"{}\" fill=\"#fbfbf8\" "
      "stroke=\"#000\" stroke-width=\"2\" vector-effect=\"non-scaling-stroke\"/>\n",
      w.width_m, w.height_m);
  // The floor's grey levels (which ground sensors read), as greys: printed in black and white
  // they are what they are.
  const auto grey = [](double g) {
    const int v = static_cast<int>(std::lround(58 + (251 - 58) * std::clamp(g, 0.0, 1.0)));
    return fmt::format("#{0:02x}{0:02x}{0:02x}", v);
  };
  if (w.floor.grey != 1.0) {
    svg += fmt::format(
        "<rect class=\"floor\" x=\"0\" y=\"0\" width=\"{}\" height=\"{}\" fill=\"{}\"/>\n",
        w.width_m, w.height_m, grey(w.floor.grey));
  }
  for (const sim::FloorPatch& p : w.floor.patches) {
    if (p.radius_m > 0) {
      svg += fmt::format(
          "<circle class=\"floor-patch\" cx=\"{:.5f}\" cy=\"{:.5f}\" r=\"{:.5f}\" "
          "fill=\"{}\"/>\n",
          p.x_m, p.y_m, p.radius_m, grey(p.grey));
    } else {
      svg += fmt::format(
          "<rect class=\"floor-patch\" x=\"{:.5f}\" y=\"{:.5f}\" width=\"{:.5f}\" "
          "height=\"{:.5f}\" transform=\"translate({:.5f} {:.5f}) rotate({:.4f})\" "
          "fill=\"{}\"/>\n",
          -p.size_x_m / 2, -p.size_y_m / 2, p.size_x_m, p.size_y_m, p.x_m, p.y_m,
          p.yaw_rad * 180.0 / std::numbers::pi, grey(p.grey));
    }
  }
  for (const sim::Light& l : w.lights) {
    // The glow's radius grows with the square root of the intensity (its area with the
    // intensity), within a tenth and a third of the arena's smaller side.
    const double side = std::min(w.width_m, w.height_m);
    const double glow =
        std::clamp(0.08 * std::sqrt(std::max(l.intensity, 0.0)) * side, 0.1 * side / 3, side / 3);
    svg += fmt::format(
        "<circle class=\"light-glow\" cx=\"{:.5f}\" cy=\"{:.5f}\" r=\"{:.5f}\" "
        "fill=\"url(#glow)\"/>\n",
        l.x_m, l.y_m, glow);
  }
  for (const sim::Box& b : w.boxes) {
    svg += fmt::format(
        "<rect class=\"box\" x=\"{:.5f}\" y=\"{:.5f}\" width=\"{:.5f}\" height=\"{:.5f}\" "
        "transform=\"translate({:.5f} {:.5f}) rotate({:.4f})\" fill=\"url(#hatch)\" "
        "stroke=\"#000\" stroke-width=\"1.2\" vector-effect=\"non-scaling-stroke\"/>\n",
        -b.size_x_m / 2, -b.size_y_m / 2, b.size_x_m, b.size_y_m, b.x_m, b.y_m,
        b.yaw_rad * 180.0 / std::numbers::pi);
  }
  for (const sim::Light& l : w.lights) {
    const double r = 6.0 / scale;
    svg += fmt::format(
        "<g class=\"light\"><circle cx=\"{0:.5f}\" cy=\"{1:.5f}\" r=\"{2:.5f}\" fill=\"#ffd21f\" "
        "stroke=\"#000\" stroke-width=\"1.2\" vector-effect=\"non-scaling-stroke\"/>"
        "<path d=\"M{3:.5f} {1:.5f}H{4:.5f}M{0:.5f} {5:.5f}V{6:.5f}\" stroke=\"#000\" "
        "stroke-width=\"1.2\" vector-effect=\"non-scaling-stroke\"/></g>\n",
        l.x_m, l.y_m, r, l.x_m - 1.6 * r, l.x_m + 1.6 * r, l.y_m - 1.6 * r, l.y_m + 1.6 * r);
  }
  // Trails: one polyline per robot and run of frames in one state.
  const std::size_t n = replay.robots();
  for (std::size_t r = 0; r < n && def.trail_from < def.frame; ++r) {
    std::size_t f = def.trail_from;
    while (f < def.frame) {
      const std::string& state = replay.state(f, r);
      const std::size_t s = named(states, state);
      std::string points;
      std::size_t g = f;
      for (; g <= def.frame; ++g) {
        const sim::Pose p = replay.pose(g, r);
        points += fmt::format("{:.4f},{:.4f} ", p.x_m, p.y_m);
        if (g > f && replay.state(g, r) != state) break;
      }
      points.pop_back();
      svg += fmt::format(
          "<polyline class=\"trail\" data-id=\"{}\" points=\"{}\" fill=\"none\" stroke=\"{}\" "
          "stroke-width=\"2\" stroke-opacity=\"0.9\" stroke-dasharray=\"{}\" "
          "vector-effect=\"non-scaling-stroke\"/>\n",
          r, points, fill(s), dash(s));
      f = std::min(g, def.frame);
      if (g > def.frame) break;
    }
  }
  // Robots: discs with a heading mark.
  for (std::size_t r = 0; r < n; ++r) {
    const sim::Pose p = replay.pose(def.frame, r);
    const std::string& state = replay.state(def.frame, r);
    const std::size_t s = named(states, state);
    const double radius = replay.radius_m(r);
    svg += fmt::format(
        "<circle class=\"robot\" data-id=\"{}\" data-state=\"{}\" cx=\"{:.5f}\" cy=\"{:.5f}\" "
        "r=\"{:.5f}\" fill=\"{}\" stroke=\"#000\" stroke-width=\"1.2\" "
        "vector-effect=\"non-scaling-stroke\"/>\n"
        "<line class=\"heading\" x1=\"{:.5f}\" y1=\"{:.5f}\" x2=\"{:.5f}\" y2=\"{:.5f}\" "
        "stroke=\"#000\" stroke-width=\"1.6\" vector-effect=\"non-scaling-stroke\"/>\n",
        r, escapeXml(state), p.x_m, p.y_m, radius, fill(s), p.x_m, p.y_m,
        p.x_m + radius * std::cos(p.yaw_rad), p.y_m + radius * std::sin(p.yaw_rad));
  }
  svg += "</g>\n";

  // Scale bar and time, under the arena.
  const double bar_m = niceLength(w.width_m / 4);
  const double bar_y = top + arena_h + 22;
  svg += fmt::format(
      "<g class=\"scale-bar\"><path d=\"M{0:.1f} {1:.1f}v6h{2:.1f}v-6\" fill=\"none\" "
      "stroke=\"#000\" stroke-width=\"1.5\"/><text x=\"{3:.1f}\" y=\"{4:.1f}\">{5:g} "
      "m</text></g>\n",
      margin, bar_y - 6, bar_m * scale, margin + bar_m * scale + 8, bar_y + 4, bar_m);
  svg += fmt::format(
      "<text class=\"time\" x=\"{:.1f}\" y=\"{:.1f}\" text-anchor=\"end\">t = {:.2f} s",
      margin + arena_w, bar_y + 4, static_cast<double>(replay.tick(def.frame)) * replay.dt_s());
  if (def.trail_from < def.frame) {
    svg += fmt::format(" (trails from {:.2f} s)",
                       static_cast<double>(replay.tick(def.trail_from)) * replay.dt_s());
  }
  svg += "</text>\n";

  // Legend: every state present in the replay, then the symbols.
  double y = top + 8;
  svg += fmt::format(
      "<g class=\"legend\"><text x=\"{}\" y=\"{}\" font-weight=\"bold\">"
      "controller state</text>\n",
      legend_x, y);
  for (std::size_t k = 0; k < states.size(); ++k) {
    if (k == 0 && states.size() > 1) continue;  // ("" only when no robot has a state machine)
    const std::size_t s = named(states, states[k]);
    y += 22;
    svg += fmt::format(
        "<circle cx=\"{:.1f}\" cy=\"{:.1f}\" r=\"7\" fill=\"{}\" stroke=\"#000\"/>"
        "<line x1=\"{:.1f}\" y1=\"{:.1f}\" x2=\"{:.1f}\" y2=\"{:.1f}\" stroke=\"{}\" "
        "stroke-width=\"1.6\" stroke-dasharray=\"{}\"/>"
        "<text x=\"{:.1f}\" y=\"{:.1f}\">{}</text>\n",
        legend_x + 7, y - 4, fill(s), legend_x + 20, y - 4, legend_x + 44, y - 4, fill(s), dash(s),
        legend_x + 52, y, states[k].empty() ? "(no state machine)" : escapeXml(states[k]));
  }
  y += 30;
  svg += fmt::format(
      "<rect x=\"{:.1f}\" y=\"{:.1f}\" width=\"14\" height=\"14\" fill=\"url(#hatch-px)\" "
      "stroke=\"#000\"/><text x=\"{:.1f}\" y=\"{:.1f}\">box</text>\n",
      legend_x, y - 11, legend_x + 52, y);
  y += 22;
  svg += fmt::format(
      "<circle cx=\"{0:.1f}\" cy=\"{1:.1f}\" r=\"6\" fill=\"#ffd21f\" stroke=\"#000\"/>"
      "<text x=\"{2:.1f}\" y=\"{3:.1f}\">light (glow: intensity)</text>\n",
      legend_x + 7, y - 4, legend_x + 52, y);
  svg += "</g>\n</svg>\n";
  return svg;
}

}  // namespace vehicles::viewer
