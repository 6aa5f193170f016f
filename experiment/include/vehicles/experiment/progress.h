// A progress line for a terminal: "\r<done>/<total> <unit>  <rate> <unit>/s  ETA <s> s",
// redrawn at most five times a second and first shown once `delay_s` have passed (so that
// short jobs print nothing).
#pragma once

#include <chrono>
#include <cstddef>
#include <ostream>
#include <string>

namespace vehicles::experiment {

class ProgressLine {
 public:
  // already: units done before this session (counted in done/total, not in the rate).
  ProgressLine(std::ostream& out, bool enabled, std::string unit, std::size_t total,
               std::size_t already = 0, double delay_s = 0.0);
  // done: units done in all, `already` included.
  void update(std::size_t done);
  // The last line, ended by a newline, when a line was shown (or the delay is 0).
  void finish(std::size_t done);

 private:
  void draw(std::size_t done, std::chrono::steady_clock::time_point now);

  std::ostream& out_;
  bool enabled_;
  std::string unit_;
  std::size_t total_, already_;
  double delay_s_;
  bool shown_ = false;
  std::chrono::steady_clock::time_point start_, last_;
};

}  // namespace vehicles::experiment
