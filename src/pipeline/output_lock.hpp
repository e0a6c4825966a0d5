#pragma once
// One writer per output folder, or per unit of it: advisory locks (flock) held for the whole
// run. The kernel drops them when the process ends, however it ends, so a killed run never
// leaves a stale lock behind.
//
// A whole run holds <output>/.lock exclusively. A unit that writes only its own files (one
// sequence's extract, odometry and errors; one cv fold), as a scheduler runs them side by side,
// holds <output>/.lock shared and <output>/.locks/<unit>.lock exclusively: units exclude a whole
// run and the same unit, not each other.
#include <filesystem>
#include <string>

namespace debias::pipeline {

class OutputLock {
 public:
  /// Takes the lock (of the whole folder when `unit` is empty); when another process holds it,
  /// waits (wait = true) or throws an InputError naming that process's pid.
  OutputLock(const std::filesystem::path& output, bool wait, const std::string& unit = "");
  ~OutputLock();
  OutputLock(const OutputLock&) = delete;
  OutputLock& operator=(const OutputLock&) = delete;

 private:
  int folder_fd_ = -1;
  int unit_fd_ = -1;
};

}  // namespace debias::pipeline
