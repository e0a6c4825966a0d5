#include "debias/pipeline/progress.hpp"

#include <unistd.h>

#include <cstdio>

namespace debias::pipeline {

Progress::Progress(std::string label, std::size_t total, std::string unit)
    : label_(std::move(label)),
      unit_(std::move(unit)),
      total_(total),
      start_(std::chrono::steady_clock::now()),
      last_draw_(start_),
      tty_(isatty(STDERR_FILENO) != 0) {}

Progress::~Progress() { finish(); }

double Progress::seconds() const {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
}

double Progress::rate() const {
  const double s = seconds();
  return s > 0 ? static_cast<double>(done_.load()) / s : 0.0;
}

void Progress::advance(std::size_t n) {
  done_ += n;
  const auto now = std::chrono::steady_clock::now();
  // Not a terminal (CI logs): a line every 10 s instead of redrawing in place.
  const double every = tty_ ? 0.25 : 10.0;
  std::unique_lock lock(mutex_, std::try_to_lock);
  if (!lock.owns_lock()) return;
  if (std::chrono::duration<double>(now - last_draw_).count() < every) return;
  last_draw_ = now;
  draw(false);
}

void Progress::finish() {
  std::lock_guard lock(mutex_);
  if (finished_) return;
  finished_ = true;
  draw(true);
}

void Progress::draw(bool final_line) {
  const std::size_t done = done_.load();
  const double s = seconds();
  const double r = s > 0 ? static_cast<double>(done) / s : 0.0;
  const double left = r > 0 && total_ > done ? static_cast<double>(total_ - done) / r : 0.0;
  const int mins = static_cast<int>(left) / 60, secs = static_cast<int>(left) % 60;
  std::fprintf(stderr, "%s%s: %zu/%zu %s, %.1f %s/s, %s %dm%02ds%s", tty_ ? "\r" : "", label_.c_str(), done, total_,
               unit_.c_str(), r, unit_.c_str(), final_line ? "took" : "left",
               final_line ? static_cast<int>(s) / 60 : mins, final_line ? static_cast<int>(s) % 60 : secs,
               (final_line || !tty_) ? "\n" : "   ");
  std::fflush(stderr);
}

}  // namespace debias::pipeline
