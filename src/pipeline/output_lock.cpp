#include "output_lock.hpp"

#include <fcntl.h>
#include <spdlog/spdlog.h>
#include <sys/file.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <string>

#include "debias/base/error.hpp"

namespace debias::pipeline {
namespace {

std::string holder(int fd) {
  char buf[32] = {};
  const ssize_t n = ::pread(fd, buf, sizeof buf - 1, 0);
  std::string pid = n > 0 ? std::string(buf, static_cast<std::size_t>(n)) : "";
  while (!pid.empty() && (pid.back() == '\n' || pid.back() == ' ')) pid.pop_back();
  return pid.empty() ? "unknown" : pid;
}

void write_pid(int fd, const std::filesystem::path& path) {
  const std::string pid = std::to_string(::getpid()) + "\n";
  if (::ftruncate(fd, 0) != 0 || ::pwrite(fd, pid.data(), pid.size(), 0) != static_cast<ssize_t>(pid.size()))
    spdlog::warn("cannot write the pid into {}: {}", path.string(), std::strerror(errno));
}

// Opens and locks `path` (LOCK_EX or LOCK_SH); `what` names it in messages, `no_pid` says who
// holds it when the file names no pid (holders of a shared lock write none).
int take(const std::filesystem::path& path, int mode, bool wait, const std::string& what,
         const std::string& no_pid = "") {
  const int fd = ::open(path.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
  if (fd < 0) throw InputError("cannot open the lock file '" + path.string() + "': " + std::strerror(errno));
  if (::flock(fd, mode | LOCK_NB) == 0) return fd;
  const int err = errno;
  if (err != EWOULDBLOCK) {
    ::close(fd);
    throw InputError("cannot lock '" + path.string() + "': " + std::strerror(err));
  }
  const std::string pid = holder(fd);
  const std::string by = pid == "unknown" && !no_pid.empty() ? no_pid : "another debias process (pid " + pid;
  if (!wait) {
    ::close(fd);
    throw InputError(what + " is in use by " + by + ", lock " + path.string() +
                     "): wait for it to finish, pass --wait, or use another output");
  }
  spdlog::info("{} is in use by {}); waiting", what, by);
  while (::flock(fd, mode) != 0 && errno == EINTR) {
  }
  return fd;
}

}  // namespace

OutputLock::OutputLock(const std::filesystem::path& output, bool wait, const std::string& unit) {
  const std::filesystem::path path = output / ".lock";
  const std::string folder = "output folder '" + output.string() + "'";
  if (unit.empty()) {
    folder_fd_ = take(path, LOCK_EX, wait, folder,
                      "debias work units (their pids in " + (output / ".locks").string() + "/*.lock");
    write_pid(folder_fd_, path);
    return;
  }
  folder_fd_ = take(path, LOCK_SH, wait, folder);
  std::error_code ec;
  std::filesystem::create_directories(output / ".locks", ec);
  const std::filesystem::path unit_path = output / ".locks" / (unit + ".lock");
  try {
    unit_fd_ = take(unit_path, LOCK_EX, wait, "unit " + unit + " of " + folder);
  } catch (...) {
    ::close(folder_fd_);
    throw;
  }
  write_pid(unit_fd_, unit_path);
}

OutputLock::~OutputLock() {
  // The pid is wiped before the lock is released, so a file naming a pid names a holder (a
  // process killed keeps its pid there, until the next holder overwrites it).
  if (unit_fd_ >= 0) {
    [[maybe_unused]] const int rc = ::ftruncate(unit_fd_, 0);
    ::close(unit_fd_);  // closing the last descriptor releases the flock
  } else if (folder_fd_ >= 0) {
    [[maybe_unused]] const int rc = ::ftruncate(folder_fd_, 0);
  }
  if (folder_fd_ >= 0) ::close(folder_fd_);
}

}  // namespace debias::pipeline
