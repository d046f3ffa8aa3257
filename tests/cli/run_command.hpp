// Runs the hopperflow program as a user would and captures its exit status and output.
#pragma once

#include <sys/wait.h>

#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "scratch.hpp"

struct CommandResult {
  int status = -1;
  std::string out;  // stdout
  std::string err;  // stderr
  std::string all() const { return out + err; }
};

// `environment`: NAME=VALUE words put before the program on the shell's command line.
inline CommandResult run_hopperflow_with(const std::string& environment, const std::string& args) {
  const std::string err_path = (scratch_dir() / "stderr").string();
  const std::string cmd =
      environment + " " + std::string(HOPPERFLOW_BINARY) + " " + args + " 2>" + err_path;
  CommandResult r;
  FILE* pipe = popen(cmd.c_str(), "r");
  if (!pipe) return r;
  std::array<char, 4096> buf{};
  while (std::fgets(buf.data(), buf.size(), pipe)) r.out += buf.data();
  const int raw = pclose(pipe);
  r.status = WIFEXITED(raw) ? WEXITSTATUS(raw) : -1;
  std::ifstream in(err_path);
  std::stringstream s;
  s << in.rdbuf();
  r.err = s.str();
  std::filesystem::remove(err_path);
  return r;
}

inline CommandResult run_hopperflow(const std::string& args) {
  return run_hopperflow_with("", args);
}
