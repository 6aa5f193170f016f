// A static SVG picture of a replayed world at one frame, for papers and READMEs: arena, boxes,
// lights, robots coloured by controller state (with a legend), trails, a scale bar and the
// time; readable when printed in black and white (boxes hatched, states told apart by
// lightness, each state's trail by its own dash pattern).
#pragma once

#include <cstddef>
#include <string>

#include "vehicles/viewer/replay.h"

namespace vehicles::viewer {

struct SnapshotDef {
  std::size_t frame = 0;       // the frame drawn
  std::size_t trail_from = 0;  // trails from this frame to `frame` (equal: no trails)
  double width_px = 640.0;     // of the arena; the legend is added to the right
  std::string title;           // shown above the arena ("" for none)
};

// The SVG document. Each robot is one <circle class="robot" data-id="i" data-state="s"> at
// cx = x_m, cy = y_m (metres, 5 decimals) inside the world group, whose transform maps metres
// to the picture (y up).
std::string snapshotSvg(const Replay& replay, const SnapshotDef& def);

}  // namespace vehicles::viewer
