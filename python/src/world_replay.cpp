// A world's replay page from Python: record() attaches the viewer's recorder, replay_html() is
// the page `vehicles view` writes, and _repr_html_ shows it inline in Jupyter (an iframe whose
// document is the self-contained page).
#include <fmt/format.h>

#include <string>

#include "py_world.h"
#include "vehicles/core/xml.h"

namespace vehicles::python {

namespace {

namespace py = pybind11;

std::string replayHtml(const PyWorld& w, const std::string& title) {
  if (!w.replay) {
    throw py::value_error("this world records no replay: call world.record() before stepping it");
  }
  std::vector<Json> panels = {w.replay->panel("", {{"seed", w.world.def().seed}}, nullptr)};
  return viewer::replayPage(viewer::replayDocument(title, std::move(panels)));
}

}  // namespace

void bindReplay(py::class_<PyWorld>& world) {
  world
      .def(
          "record",
          [](PyWorld& w, std::uint64_t every) {
            if (w.replay) throw py::value_error("this world already records a replay");
            w.replay = std::make_unique<viewer::Replay>(w.world, every);
            w.recorder = std::make_unique<viewer::Recorder>(*w.replay, every);
            w.world.addObserver(w.recorder.get());
          },
          py::arg("every") = 1,
          "Records a frame of every `every`-th step from now on, for replay_html() and Jupyter "
          "(as vehicles view --every).")
      .def_property_readonly("recording", [](const PyWorld& w) { return w.replay != nullptr; })
      .def("replay_html", &replayHtml, py::arg("title") = "vehicles",
           "The replay page of the frames recorded so far (self-contained HTML, as vehicles view "
           "writes it).")
      .def("_repr_html_", [](const PyWorld& w) -> std::string {
        if (!w.replay) {
          return fmt::format(
              "<p>vehicles.World: {} robots, tick {}, {:g} s. (world.record() before stepping "
              "shows the replay here.)</p>",
              w.world.robotCount(), w.world.tick(), w.world.time_s());
        }
        return "<iframe style=\"width: 100%; height: 640px; border: 0\" srcdoc=\"" +
               escapeXml(replayHtml(w, "vehicles")) + "\"></iframe>";
      });
}

}  // namespace vehicles::python
