// Shared pieces of the command-line program: how subcommands register, and output helpers.
#pragma once

#include <CLI/CLI.hpp>
#include <functional>
#include <string>

#include "common/files.hpp"
#include "common/format.hpp"

namespace hopperflow::cli {

// A subcommand stores what to run here; main() runs it after parsing. Returns the exit status.
using Action = std::function<int()>;

void add_arc_commands(CLI::App& app, Action& action);
void add_run_command(CLI::App& app, Action& action);
void add_sweep_commands(CLI::App& app, Action& action);
void add_bench_command(CLI::App& app, Action& action);
void add_report_command(CLI::App& app, Action& action);
void add_study_command(CLI::App& app, Action& action);
void add_bench_fcrit_command(CLI::App& bench, Action& action);        // under `bench`
void add_bench_groundtruth_command(CLI::App& bench, Action& action);  // under `bench`
void add_bench_early_stop_command(CLI::App& bench, Action& action);   // under `bench`

// Output formats shared by the table-printing commands.
enum class Format { md, csv, json };
void add_format_option(CLI::App& cmd, Format& format, const std::string& allowed = "md|csv|json");

// Output folders and files, and numbers for tables (engine/common): the same for every command.
using hopperflow::fixed;
using hopperflow::make_out_dir;
using hopperflow::print_or_write;
using hopperflow::write_file;

}  // namespace hopperflow::cli
