// hopperflow study: the analyses that read several sweep databases together
// (results/REPRODUCTION.md). `study collapse`: which vibration variable P(total) and the time to
// discharge follow, over probability sweeps at several amplitudes (sweeps/collapse_study.hpp).
// `study arch`: where the blocked arch stands when vibration starts (sweeps/arch_study.hpp).
// `study summary`: the paper's claims beside the databases' answers (sweeps/summary.hpp).
#include <filesystem>
#include <fstream>
#include <sstream>

#include "command.hpp"
#include "common/input_error.hpp"
#include "sweeps/arch_study.hpp"
#include "sweeps/collapse_study.hpp"
#include "sweeps/summary.hpp"

namespace hopperflow::cli {
namespace {

struct CollapseOptions {
  std::vector<std::string> dbs;
  std::string out, figures;
};

int study_collapse(const CollapseOptions& o) {
  const sweeps::CollapseStudy study = sweeps::read_collapse_study(o.dbs);
  print_or_write(o.out, sweeps::collapse_markdown(study));
  sweeps::collapse_figures(study, o.figures);
  return 0;
}

struct ArchOptions {
  std::vector<std::string> sweeps;
  std::string out;
  int threads = 1;
  int strong = 20;
  double f = 0.0;
};

int study_arch(const ArchOptions& o) {
  const std::vector<sweeps::ArchCell> cells =
      sweeps::run_arch_study(o.sweeps, o.threads, o.strong, o.f);
  print_or_write(o.out, sweeps::arch_markdown(cells, o.strong, o.f));
  return 0;
}

struct SummaryOptions {
  std::string claims, root = ".", into, out;
};

int study_summary(const SummaryOptions& o) {
  const std::string table = sweeps::summary_markdown(sweeps::summarise(o.claims, o.root));
  if (o.into.empty()) {
    print_or_write(o.out, table);
    return 0;
  }
  std::ifstream in(o.into);
  if (!in) throw InputError("--into", "cannot read '" + o.into + "'");
  std::ostringstream text;
  text << in.rdbuf();
  const std::string spliced = sweeps::splice_summary(text.str(), table);
  write_file(o.into, spliced);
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
  static ArchOptions a;
  CLI::App* arch = study->add_subcommand(
      "arch",
      "Where the arch stands when vibration starts: every cell of probability sweeps (cells\n"
      "differing only in f are one) run to t_vib for each replicate seed, and the blocked bed\n"
      "read off its contacts: the share of its weight the vibrators and the walls carry, the\n"
      "height of the strongest contacts and how many touch a vibrator, the height of the\n"
      "arch's free lower surface at the centre and at the feet (mean and standard error over\n"
      "the replicates whose bed held; Markdown on stdout or --out)");
  arch->add_option("SWEEP", a.sweeps, "probability sweep files, e.g. sweeps/collapse-2d-a0.3.json")
      ->required()
      ->check(CLI::ExistingFile);
  arch->add_option("--out", a.out, "Write the table to this file instead of stdout");
  arch->add_option("--threads", a.threads, "Runs in parallel (the same numbers at any count)")
      ->check(CLI::Range(1, 1024));
  arch->add_option("--strong", a.strong, "How many of the strongest contacts to rank")
      ->check(CLI::Range(1, 100000));
  arch->add_option("--f", a.f,
                   "Also vibrate each replicate at this frequency (Hz) to t_end and read the beds "
                   "that still held there: where the arch stands after vibration")
      ->check(CLI::Range(0.0, 1e6));
  arch->callback([&action] { action = [] { return study_arch(a); }; });
  static SummaryOptions m;
  CLI::App* sum = study->add_subcommand(
      "summary",
      "The paper's claims beside what the databases give, each with the verdict of a rule\n"
      "stated beside it (claims file: results/summary.json; the rules: sweeps/summary.hpp):\n"
      "a Markdown table on stdout, to --out, or spliced into --into between the lines\n"
      "'<!-- summary:begin -->' and '<!-- summary:end -->'");
  sum->add_option("CLAIMS", m.claims, "claims file, e.g. results/summary.json")
      ->required()
      ->check(CLI::ExistingFile);
  sum->add_option("--root", m.root, "Folder the claims' database paths are relative to (.)");
  sum->add_option("--out", m.out, "Write the table to this file instead of stdout");
  sum->add_option("--into", m.into, "Replace the summary of this Markdown file (REPRODUCTION.md)")
      ->check(CLI::ExistingFile);
  sum->callback([&action] { action = [] { return study_summary(m); }; });
}

}  // namespace hopperflow::cli
