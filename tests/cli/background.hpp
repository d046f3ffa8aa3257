// A hopperflow command run in the background (fork and exec), for the tests that act while it
// runs: kill it part-way (resume after SIGKILL), or hold its lock while another command tries.
#pragma once

#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <csignal>
#include <string>
#include <thread>
#include <vector>

class Background {
 public:
  // Starts `hopperflow ARGS...`; stdout and stderr are the test's.
  explicit Background(const std::vector<std::string>& args) {
    std::vector<std::string> argv{HOPPERFLOW_BINARY};
    argv.insert(argv.end(), args.begin(), args.end());
    std::vector<char*> raw;
    raw.reserve(argv.size() + 1);
    for (std::string& a : argv) raw.push_back(a.data());
    raw.push_back(nullptr);
    pid_ = fork();
    if (pid_ == 0) {
      execv(HOPPERFLOW_BINARY, raw.data());
      _exit(127);
    }
  }
  Background(const Background&) = delete;
  Background& operator=(const Background&) = delete;
  ~Background() {
    if (pid_ > 0) kill_now();
  }

  bool started() const { return pid_ > 0; }

  // Polls `ready` every `every` until it holds or `limit` has passed; whether it held (the
  // limit is long only for a loaded machine).
  template <class Ready>
  static bool wait_for(Ready&& ready, std::chrono::milliseconds every,
                       std::chrono::milliseconds limit = std::chrono::minutes(1)) {
    for (auto waited = std::chrono::milliseconds(0); waited < limit; waited += every) {
      if (ready()) return true;
      std::this_thread::sleep_for(every);
    }
    return ready();
  }

  // SIGKILL, then reaps it; true when the signal ended it, i.e. it was still running.
  bool kill_now() {
    if (pid_ <= 0) return false;
    kill(pid_, SIGKILL);
    int status = 0;
    waitpid(pid_, &status, 0);
    pid_ = -1;
    return WIFSIGNALED(status) && WTERMSIG(status) == SIGKILL;
  }

 private:
  pid_t pid_ = -1;
};
