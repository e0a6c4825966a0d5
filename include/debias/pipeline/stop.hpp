#pragma once
// A clean stop on SIGTERM or SIGINT (what a scheduler sends before SIGKILL on scancel, a time
// limit or preemption): the signal only sets a flag, and a stage checks it where stopping
// leaves its store resumable (before a frame batch, a frame or a fit). The stop then unwinds as
// StopRequested, so published files stay intact and partial ones are what a rerun resumes from.
#include <stdexcept>
#include <string>

namespace debias::pipeline {

class StopRequested : public std::runtime_error {
 public:
  StopRequested(const std::string& where, int signal);
  [[nodiscard]] int signal() const { return signal_; }

 private:
  int signal_;
};

/// Exit code of a run stopped by a signal: 128 + the signal, as the shell reports a process it
/// killed, so a scheduler records the task as failed.
inline int stop_exit_code(const StopRequested& e) { return 128 + e.signal(); }

/// Installs the SIGTERM and SIGINT handlers (once; a second signal of the same kind then ends the
/// process at once).
void install_stop_handlers();

/// The signal that asked for a stop, or 0.
int stop_signal();

/// Throws StopRequested naming `where` when a stop was asked for.
void stop_point(const std::string& where);

}  // namespace debias::pipeline
