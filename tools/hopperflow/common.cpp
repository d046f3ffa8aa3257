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

}  // namespace hopperflow::cli
