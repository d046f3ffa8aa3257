#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>

#include "command.hpp"
#include "common/input_error.hpp"

namespace hopperflow::cli {

void add_format_option(CLI::App& cmd, Format& format, const std::string& allowed) {
  std::map<std::string, Format> names{
      {"md", Format::md}, {"csv", Format::csv}, {"json", Format::json}};
  for (auto it = names.begin(); it != names.end();)
    it = allowed.find(it->first) == std::string::npos ? names.erase(it) : std::next(it);
  cmd.add_option("--format", format, "Output format: " + allowed)
      ->transform(CLI::CheckedTransformer(names, CLI::ignore_case))
      ->default_str("md");
}

void make_out_dir(const std::string& dir, const std::string& option) {
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec || !std::filesystem::is_directory(dir))
    throw InputError(option,
                     "cannot create folder '" + dir + "'" + (ec ? ": " + ec.message() : ""));
}

void write_file(const std::string& path, const std::string& text, const std::string& option) {
  std::ofstream f(path, std::ios::binary);
  if (!f) throw InputError(option, "cannot write '" + path + "'");
  f << text;
  f.close();
  if (!f) throw InputError(option, "could not finish writing '" + path + "' (disk full?)");
}

std::string fixed(double v, int digits) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*f", digits, v);
  return buf;
}

}  // namespace hopperflow::cli
