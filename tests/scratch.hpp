// The test process's scratch folder: databases, pictures and outputs that a test writes go here,
// and the folder goes with the process, so a suite leaves nothing in the temporary folder.
#pragma once

#include <unistd.h>

#include <filesystem>
#include <string>
#include <system_error>

// <temporary folder>/hopperflow_test_<process id>: two suites running at once do not meet. Made
// empty on first use, removed with everything in it when the process exits normally (a crashed
// test leaves it for a look).
inline const std::filesystem::path& scratch_dir() {
  struct Scratch {
    std::filesystem::path path =
        std::filesystem::temp_directory_path() / ("hopperflow_test_" + std::to_string(getpid()));
    Scratch() {
      std::filesystem::remove_all(path);
      std::filesystem::create_directories(path);
    }
    Scratch(const Scratch&) = delete;
    Scratch& operator=(const Scratch&) = delete;
    ~Scratch() {
      std::error_code ignored;
      std::filesystem::remove_all(path, ignored);
    }
  };
  static const Scratch scratch;
  return scratch.path;
}

// A database path in the scratch folder, with any leftover of an earlier test of this process (and
// its WAL files) removed.
inline std::string fresh_temp_db(const std::string& name) {
  std::string path = (scratch_dir() / (name + ".sqlite")).string();
  for (const char* ext : {"", "-wal", "-shm"}) std::filesystem::remove(path + ext);
  return path;
}
