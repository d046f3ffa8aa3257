// hopperflow study: the analyses that read several sweep databases together
// (results/REPRODUCTION.md). `study collapse`: which vibration variable P(total) and the time to
// discharge follow, over probability sweeps at several amplitudes (sweeps/collapse_study.hpp).
#include <iostream>

#include "command.hpp"
#include "sweeps/collapse_study.hpp"

namespace hopperflow::cli {
namespace {

struct CollapseOptions {
  std::vector<std::string> dbs;
  std::string out, figures;
};

int study_collapse(const CollapseOptions& o) {
  const sweeps::CollapseStudy study = sweeps::read_collapse_study(o.dbs);
  const std::string md = sweeps::collapse_markdown(study);
  if (o.out.empty())
    std::cout << md;
  else
    write_file(o.out, md);
  sweeps::collapse_figures(study, o.figures);
  return 0;
}

}  // namespace

void add_study_command(CLI::App& app, Action& action) {
  CLI::App* study = app.add_subcommand(
      "study", "Analyses over several sweep databases together (results/REPRODUCTION.md)");
  study->require_subcommand(1);
  static CollapseOptions o;
  CLI::App* c = study->add_subcommand(
      "collapse",
      "Which vibration variable breaks the arch: probability sweeps at several amplitudes\n"
      "(sweeps/collapse-2d-a*.json) read cell by cell (B, h); P(total) put on one axis, the\n"
      "displacement A, Gamma = A (2 pi f)^2 / g, v = 2 pi A f or f alone, fitted as one\n"
      "non-decreasing curve and scored by its held-out log loss against a curve of f per\n"
      "amplitude; P(total) and the median time to discharge at matched Gamma and v\n"
      "(Markdown on stdout or --out; figures into --figures)");
  c->add_option("DB", o.dbs, "probability sweep databases, e.g. results/collapse-2d-a0.3.sqlite")
      ->required()
      ->check(CLI::ExistingFile);
  c->add_option("--out", o.out, "Write the tables to this file instead of stdout");
  c->add_option("--figures", o.figures,
                "Folder for the PNG figures: per cell P(total) against Gamma, v and cycles, a "
                "line per amplitude with its 90 % band; the loss against the exponent");
  c->callback([&action] { action = [] { return study_collapse(o); }; });
}

}  // namespace hopperflow::cli
