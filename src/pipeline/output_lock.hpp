#pragma once
// One writer per output folder: an advisory lock (flock) on <output>/.lock, held for the whole
// run. The kernel drops it when the process ends, however it ends, so a killed run never leaves
// a stale lock behind.
#include <filesystem>

namespace debias::pipeline {

class OutputLock {
 public:
  /// Takes the lock; when another process holds it, waits (wait = true) or throws an InputError
  /// naming that process's pid.
  OutputLock(const std::filesystem::path& output, bool wait);
  ~OutputLock();
  OutputLock(const OutputLock&) = delete;
  OutputLock& operator=(const OutputLock&) = delete;

 private:
  int fd_ = -1;
};

}  // namespace debias::pipeline
