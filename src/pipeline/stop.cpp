#include "debias/pipeline/stop.hpp"

#include <csignal>

#include <atomic>
#include <string>

namespace debias::pipeline {
namespace {

std::atomic<int> requested{0};

void on_stop_signal(int sig) { requested.store(sig); }

std::string signal_name(int sig) {
  if (sig == SIGTERM) return "SIGTERM";
  if (sig == SIGINT) return "SIGINT";
  return "signal " + std::to_string(sig);
}

}  // namespace

StopRequested::StopRequested(const std::string& where, int signal)
    : std::runtime_error("stopped by " + signal_name(signal) + " at " + where +
                         "; the published stage files are intact and a rerun resumes from them"),
      signal_(signal) {}

void install_stop_handlers() {
  struct sigaction sa {};
  sa.sa_handler = on_stop_signal;
  sigemptyset(&sa.sa_mask);
  sa.sa_flags = SA_RESETHAND;  // a second signal is not caught: it ends the process
  sigaction(SIGTERM, &sa, nullptr);
  sigaction(SIGINT, &sa, nullptr);
}

int stop_signal() { return requested.load(); }

void stop_point(const std::string& where) {
  if (const int sig = requested.load(); sig != 0) throw StopRequested(where, sig);
}

}  // namespace debias::pipeline
