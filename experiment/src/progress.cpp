#include "vehicles/experiment/progress.h"

#include <fmt/format.h>

namespace vehicles::experiment {

ProgressLine::ProgressLine(std::ostream& out, bool enabled, std::string unit, std::size_t total,
                           std::size_t already, double delay_s)
    : out_(out),
      enabled_(enabled),
      unit_(std::move(unit)),
      total_(total),
      already_(already),
      delay_s_(delay_s),
      start_(std::chrono::steady_clock::now()),
      last_(start_ - std::chrono::seconds(1)) {}

void ProgressLine::update(std::size_t done) {
  if (!enabled_) return;
  const auto now = std::chrono::steady_clock::now();
  if (now - last_ < std::chrono::milliseconds(200)) return;
  if (std::chrono::duration<double>(now - start_).count() < delay_s_) return;
  draw(done, now);
}

void ProgressLine::finish(std::size_t done) {
  if (!enabled_ || (!shown_ && delay_s_ > 0)) return;
  draw(done, std::chrono::steady_clock::now());
  out_ << "\n";
  out_.flush();
}

void ProgressLine::draw(std::size_t done, std::chrono::steady_clock::time_point now) {
  last_ = now;
  shown_ = true;
  const double elapsed = std::chrono::duration<double>(now - start_).count();
  const double rate = elapsed > 0 ? static_cast<double>(done - already_) / elapsed : 0.0;
  const double eta = rate > 0 ? static_cast<double>(total_ - done) / rate : 0.0;
  out_ << fmt::format("\r{}/{} {}  {:.1f} {}/s  ETA {:.0f} s   ", done, total_, unit_, rate, unit_,
                      eta);
  out_.flush();
}

}  // namespace vehicles::experiment
