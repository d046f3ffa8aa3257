// The lock that keeps one `hopperflow sweep` process per database file.
#pragma once

#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <string>

#include "common/input_error.hpp"
#include "sweeps/store.hpp"

namespace hopperflow::cli {

// One sweep process per database: an exclusive flock on DB.lock for the whole sweep, released
// by the kernel when the process ends, however it ends. A second sweep on the same file would run
// the same pending cells again; it is refused instead.
class SweepLock {
 public:
  explicit SweepLock(const std::string& db) : path_(sweeps::sweep_lock_path(db)) {
    fd_ = ::open(path_.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
    if (fd_ < 0)
      throw hopperflow::InputError(
          "--db", "cannot create the lock file '" + path_ + "': " + std::strerror(errno));
    if (::flock(fd_, LOCK_EX | LOCK_NB) != 0) {
      ::close(fd_);
      throw hopperflow::InputError(
          "--db", "another `hopperflow sweep` is running on '" + db + "' (it holds '" + path_ +
                      "'): wait for it to end, or stop it and run this command again");
    }
  }
  ~SweepLock() { ::close(fd_); }
  SweepLock(const SweepLock&) = delete;
  SweepLock& operator=(const SweepLock&) = delete;

 private:
  std::string path_;
  int fd_ = -1;
};

}  // namespace hopperflow::cli
