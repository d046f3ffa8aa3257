// Output files of the commands and benchmarks: a folder made or refused, a file written whole or
// refused, both as bad input naming the option (exit 2), never silently lost.
#pragma once

#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <iostream>
#include <string>

#include "common/input_error.hpp"

namespace hopperflow {

// Creates the folder `dir` (and its parents) or throws InputError naming `option`.
inline void make_out_dir(const std::string& dir, const std::string& option = "--out") {
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec || !std::filesystem::is_directory(dir))
    throw InputError(option,
                     "cannot create folder '" + dir + "'" + (ec ? ": " + ec.message() : ""));
}

// Writes `text` to the file `path`, or throws InputError naming `option` if it cannot be opened
// or finished (a full disk).
inline void write_file(const std::string& path, const std::string& text,
                       const std::string& option = "--out") {
  std::ofstream f(path, std::ios::binary);
  if (!f) throw InputError(option, "cannot write '" + path + "'");
  f << text;
  f.close();
  if (!f) throw InputError(option, "could not finish writing '" + path + "' (disk full?)");
}

// Writes `text` to the file `path`, or to standard output when `path` is empty (the commands'
// `--out`).
inline void print_or_write(const std::string& path, const std::string& text) {
  if (path.empty())
    std::cout << text;
  else
    write_file(path, text);
}

// Writes `text` to a temporary file beside `path` and renames it over `path`: a reader sees the
// old file or the whole new one, never a part, and a failure leaves the old file as it was.
inline void replace_file(const std::string& path, const std::string& text,
                         const std::string& option = "--out") {
  const std::filesystem::path target(path);
  std::string name = ".";  // appended piece by piece: GCC 12 warns falsely on a + chain here
  name += target.filename().string();
  name += '.';
  name += std::to_string(::getpid());
  name += ".tmp";
  const std::filesystem::path temporary = target.parent_path() / name;
  try {
    write_file(temporary.string(), text, option);
  } catch (const InputError&) {
    std::error_code ignored;
    std::filesystem::remove(temporary, ignored);
    throw;
  }
  std::error_code ec;
  std::filesystem::rename(temporary, target, ec);
  if (ec) {
    std::filesystem::remove(temporary, ec);
    throw InputError(option, "cannot write '" + path + "': " + ec.message());
  }
}

}  // namespace hopperflow
