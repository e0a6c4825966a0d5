#pragma once
// A progress line on stderr for long work: done/total, items/s, time left. Thread-safe;
// redraws at most a few times a second.
#include <atomic>
#include <chrono>
#include <mutex>
#include <string>

namespace debias::pipeline {

class Progress {
 public:
  Progress(std::string label, std::size_t total, std::string unit = "frames");
  ~Progress();
  Progress(const Progress&) = delete;
  Progress& operator=(const Progress&) = delete;
  void advance(std::size_t n = 1);
  /// Prints the final line (also done by the destructor).
  void finish();
  [[nodiscard]] double seconds() const;
  [[nodiscard]] double rate() const;

 private:
  void draw(bool final_line);
  std::string label_, unit_;
  std::size_t total_;
  std::atomic<std::size_t> done_{0};
  std::chrono::steady_clock::time_point start_, last_draw_;
  std::mutex mutex_;
  bool finished_ = false;
  bool tty_;
};

}  // namespace debias::pipeline
