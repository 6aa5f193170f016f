// vehicles.sweep / vehicles.compare: runSweep on a thread of its own while the calling thread
// waits with the GIL released, checking for signals; Ctrl-C (KeyboardInterrupt) stops the sweep
// the way a failed run does (the runs in flight are finished and journaled, nothing else starts)
// by making its progress stream throw, and the KeyboardInterrupt is raised once it has stopped.
#include "vehicles/experiment/sweep.h"

#include <pybind11/stl.h>

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <filesystem>
#include <mutex>
#include <ostream>
#include <streambuf>
#include <thread>

#include "bindings.h"
#include "vehicles/core/controller.h"
#include "vehicles/core/errors.h"
#include "vehicles/experiment/experiment.h"

namespace vehicles::python {

namespace {

struct Interrupted : std::runtime_error {
  Interrupted() : std::runtime_error("interrupted") {}
};

// The sweep's progress stream: drops the text (or passes it to stderr), and throws once a stop
// is asked for. (A streambuf's exception reaches the sweep through the ostream, whose mask has
// badbit set.)
class StopBuffer : public std::streambuf {
 public:
  StopBuffer(std::atomic<bool>& stop, bool show) : stop_(stop), show_(show) {}

 protected:
  int_type overflow(int_type c) override {
    check();
    if (show_ && c != traits_type::eof()) std::fputc(c, stderr);
    return traits_type::not_eof(c);
  }
  std::streamsize xsputn(const char* s, std::streamsize n) override {
    check();
    if (show_) std::fwrite(s, 1, static_cast<std::size_t>(n), stderr);
    return n;
  }

 private:
  void check() const {
    if (stop_) throw Interrupted();
  }
  std::atomic<bool>& stop_;
  bool show_;
};

std::string defaultOut(const std::string& experiment_file) {
  return (std::filesystem::path("results") / std::filesystem::path(experiment_file).stem())
      .string();
}

py::dict sweep(const std::string& path, int jobs, std::string out, bool resume, bool compare,
               const std::string& factor, const std::string& baseline, bool progress) {
  Json document = loadJsonFile(path);
  if (compare) {
    if (!document.is_object()) throw py::value_error(path + ": an experiment object is expected");
    if (!factor.empty()) document["compare"]["factor"] = factor;
    if (!baseline.empty()) document["compare"]["baseline"] = baseline;
    if (!document.contains("compare")) {
      throw py::value_error(path + " has no \"compare\" block; add one or give factor (and " +
                            "baseline)");
    }
  }
  const experiment::Experiment e = experiment::experimentFromJson(document, path, registry());
  experiment::SweepOptions o;
  o.out_dir = out.empty() ? defaultOut(path) : out;
  o.jobs = jobs;
  o.resume = resume;
  o.progress = true;  // (the stream that can stop it)
  o.command_line = std::string("python: vehicles.") + (compare ? "compare" : "sweep") + "(" + path +
                   ", jobs=" + std::to_string(jobs) + ")";
  std::atomic<bool> stop{false};
  StopBuffer buffer(stop, progress);
  std::ostream stream(&buffer);
  stream.exceptions(std::ios::badbit);

  experiment::SweepOutcome s;
  std::exception_ptr error;
  bool finished = false;
  std::mutex mutex;
  std::condition_variable done;
  bool interrupted = false;
  {
    py::gil_scoped_release release;
    std::thread worker([&] {
      try {
        s = experiment::runSweep(e, registry(), o, stream);
      } catch (...) {
        error = std::current_exception();
      }
      std::lock_guard<std::mutex> lock(mutex);
      finished = true;
      done.notify_all();
    });
    std::unique_lock<std::mutex> lock(mutex);
    while (!done.wait_for(lock, std::chrono::milliseconds(100), [&] { return finished; })) {
      if (interrupted) continue;
      lock.unlock();
      {
        py::gil_scoped_acquire gil;
        if (PyErr_CheckSignals() != 0) {
          // (the KeyboardInterrupt is raised again below, once the sweep has stopped)
          PyErr_Clear();
          interrupted = true;
          stop = true;
        }
      }
      lock.lock();
    }
    lock.unlock();
    worker.join();
  }
  if (interrupted) {
    PyErr_SetNone(PyExc_KeyboardInterrupt);
    throw py::error_already_set();
  }
  if (error) std::rethrow_exception(error);
  py::dict result;
  result["out"] = o.out_dir;
  result["total"] = s.total;
  result["recorded"] = s.recorded;
  result["ran"] = s.ran;
  result["wall_s"] = s.wall_s;
  result["jobs"] = s.jobs;
  result["complete"] = s.complete;
  result["summary_text"] = s.summary_text;
  result["compare_text"] = s.compare_text;
  result["analysis_text"] = s.analysis_text;
  result["figures"] = s.figures;
  return result;
}

}  // namespace

void bindSweeps(py::module_& m) {
  m.def("_sweep", &sweep, py::arg("path"), py::arg("jobs"), py::arg("out"), py::arg("resume"),
        py::arg("compare"), py::arg("factor"), py::arg("baseline"), py::arg("progress"));
}

}  // namespace vehicles::python
