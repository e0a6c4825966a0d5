#include "output_lock.hpp"

#include <fcntl.h>
#include <spdlog/spdlog.h>
#include <sys/file.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <string>

#include "debias/io/error.hpp"

namespace debias::pipeline {
namespace {

std::string holder(int fd) {
  char buf[32] = {};
  const ssize_t n = ::pread(fd, buf, sizeof buf - 1, 0);
  std::string pid = n > 0 ? std::string(buf, static_cast<std::size_t>(n)) : "";
  while (!pid.empty() && (pid.back() == '\n' || pid.back() == ' ')) pid.pop_back();
  return pid.empty() ? "unknown" : pid;
}

}  // namespace

OutputLock::OutputLock(const std::filesystem::path& output, bool wait) {
  const std::filesystem::path path = output / ".lock";
  fd_ = ::open(path.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
  if (fd_ < 0) throw InputError("cannot open the lock file '" + path.string() + "': " + std::strerror(errno));
  if (::flock(fd_, LOCK_EX | LOCK_NB) != 0) {
    const int err = errno;
    if (err != EWOULDBLOCK) {
      ::close(fd_);
      throw InputError("cannot lock '" + path.string() + "': " + std::strerror(err));
    }
    const std::string pid = holder(fd_);
    if (!wait) {
      ::close(fd_);
      throw InputError("output folder '" + output.string() + "' is in use by another debias process (pid " + pid +
                       ", lock " + path.string() + "): wait for it to finish, pass --wait, or use another output");
    }
    spdlog::info("output folder {} is in use by pid {}; waiting", output.string(), pid);
    while (::flock(fd_, LOCK_EX) != 0 && errno == EINTR) {
    }
  }
  const std::string pid = std::to_string(::getpid()) + "\n";
  if (::ftruncate(fd_, 0) != 0 || ::pwrite(fd_, pid.data(), pid.size(), 0) != static_cast<ssize_t>(pid.size()))
    spdlog::warn("cannot write the pid into {}: {}", path.string(), std::strerror(errno));
}

OutputLock::~OutputLock() {
  if (fd_ >= 0) ::close(fd_);  // closing the last descriptor releases the flock
}

}  // namespace debias::pipeline
