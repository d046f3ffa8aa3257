// Shared pieces of the command-line program: how subcommands register, and output helpers.
#pragma once

#include <CLI/CLI.hpp>
#include <functional>
#include <string>

namespace hopperflow::cli {

// A subcommand stores what to run here; main() runs it after parsing. Returns the exit status.
using Action = std::function<int()>;

void add_arc_commands(CLI::App& app, Action& action);
void add_run_command(CLI::App& app, Action& action);
void add_sweep_commands(CLI::App& app, Action& action);
void add_bench_command(CLI::App& app, Action& action);
void add_report_command(CLI::App& app, Action& action);
void add_bench_fcrit_command(CLI::App& bench, Action& action);  // under `bench`

// Output formats shared by the table-printing commands.
enum class Format { md, csv, json };
void add_format_option(CLI::App& cmd, Format& format, const std::string& allowed = "md|csv|json");

// Creates the output folder `dir` (and its parents) or throws InputError naming `option`: a folder
// that cannot be made is bad input (exit 2), the same for every command.
void make_out_dir(const std::string& dir, const std::string& option = "--out");

// Writes `text` to the file `path`, or throws InputError naming `option` if it cannot be opened
// or finished (a full disk): no output is ever silently lost.
void write_file(const std::string& path, const std::string& text,
                const std::string& option = "--out");

// Fixed-point number for tables.
std::string fixed(double v, int digits);

}  // namespace hopperflow::cli
