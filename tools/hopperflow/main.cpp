// hopperflow: vibration-induced flow of cohesive powders in wedge hoppers, by a stress-arc
// continuum model and a DEM of cohesive spheres. Exit status: 0 success, 2 bad input,
// 1 internal failure.
#include <cstdio>
#include <exception>
#include <iostream>

#include "command.hpp"
#include "common/input_error.hpp"
#include "dem/pair_lanes.hpp"
#include "version.hpp"

namespace {

// Builds the command line, parses it and runs the subcommand: the exit status, with the known
// failures (a bad command line, bad input, an internal error) reported.
int run(int argc, char** argv) {
  CLI::App app{
      "hopperflow - where, at what frequency and amplitude, must a vibrator sit on a wedge hopper "
      "to\n"
      "make a cohesive powder flow? A stress-arc continuum model (Enstad/Matchett) and a DEM\n"
      "of cohesive spheres (Langston, Matchett et al., Granular Matter 2009).\n\n"
      "Exit status: 0 success, 2 bad input (the message names the field and the rule),\n"
      "1 internal failure.",
      "hopperflow"};
  app.set_version_flag("--version", std::string(hopperflow::cli::kVersion));
  app.require_subcommand(1);
  hopperflow::cli::Action action;
  hopperflow::cli::add_arc_commands(app, action);
  hopperflow::cli::add_run_command(app, action);
  hopperflow::cli::add_sweep_commands(app, action);
  hopperflow::cli::add_report_command(app, action);
  hopperflow::cli::add_study_command(app, action);
  hopperflow::cli::add_bench_command(app, action);
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    std::cerr << "hopperflow: " << e.what() << "\n(run with --help for usage)\n";
    return 2;
  }
  try {
    hopperflow::dem::pair_kernel();  // HOPPERFLOW_PAIR_KERNEL checked before any work
    return action ? action() : 0;
  } catch (const hopperflow::InputError& e) {
    std::cerr << "hopperflow: bad input: " << e.what() << "\n";
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "hopperflow: internal failure: " << e.what() << "\n";
    return 1;
  }
}

}  // namespace

// Whatever run() lets through (a failure while the command line is built, or an exception of no
// std::exception type) ends the program with a message and the internal-failure status too.
int main(int argc, char** argv) {
  try {
    return run(argc, argv);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "hopperflow: internal failure: %s\n", e.what());
  } catch (...) {
    std::fputs("hopperflow: internal failure: unknown exception\n", stderr);
  }
  return 1;
}
