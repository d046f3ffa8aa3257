// hopperflow bench accuracy | impact | savings | scaling | float | stress | profile | footprint |
// fcrit | groundtruth | early-stop: the command line of the benchmark experiments
// (tools/lab/lab.hpp, sweeps/synthetic.hpp, sweeps/early_stop_replay.hpp).
#include "command.hpp"
#include "lab/lab.hpp"

namespace hopperflow::cli {
namespace {

bench::BenchOptions o;  // the options of the one bench subcommand a command line runs

void add_common(CLI::App* c) {
  c->add_option("--scenes", o.scenes,
                "Folder with paper-2d.json and paper-3d.json (default sweeps/scenes)");
  c->add_option("--out", o.out,
                "Folder for the tables (.md), plots (.png) and raw numbers (.json)");
}

// The timed-window options that scaling and profile share: --steps, --repeat, --threads, --set.
void add_window_options(CLI::App* c, const char* repeat_help, const char* threads_help,
                        const char* set_help) {
  c->add_option("--steps", o.steps, "Steps timed after the gate opens (default 5000)")
      ->check(CLI::Range(10L, 10000000L));
  c->add_option("--repeat", o.repeat, repeat_help)->check(CLI::Range(1, 20));
  c->add_option("--threads", o.threads, threads_help)->check(CLI::Range(1, 256));
  c->add_option("--set", o.sets, set_help);
}

// --kernels: the 3D pair kernels a bench times side by side, with what it says of them.
void add_kernels_option(CLI::App* c, const std::string& help) {
  c->add_option("--kernels", o.kernels, help)->check(CLI::IsMember({"scalar", "lanes"}));
}

void add_scaling_command(CLI::App& bench, Action& action) {
  CLI::App* sc = bench.add_subcommand(
      "scaling",
      "3D cost per particle-step against N (slab depth W = 5 D (N/2500)^(1/3), at least 2 D), on "
      "each thread count; every size filled once, then all sizes and counts timed taking turns "
      "(3-6 min; N = 100000 adds 30-40 min of fill)");
  add_common(sc);
  sc->add_option("--sizes", o.sizes, "Particle counts (default 1000 2500 5000 10000)")
      ->check(CLI::Range(10, 200000));
  add_window_options(sc, "Timed windows per size and thread count (default 3)",
                     "Threads inside a step, each count timed side by side and its final state "
                     "compared with the first count's (default 1), e.g. 1 2",
                     "Override a scene field of every size, NAME=VALUE, e.g. W=5; an explicit "
                     "t_open replaces the one sized for the poured rows, e.g. with "
                     "fill_placement=heap t_open=0.15");
  add_kernels_option(
      sc,
      "3D pair kernels, each timed side by side and its final state compared: scalar, lanes "
      "(AVX-512; the same run to the bit) (default: the one runs use, lanes where the processor "
      "has AVX-512F and VL, else scalar; HOPPERFLOW_PAIR_KERNEL chooses)");
  sc->callback([&action] { action = [] { return bench::run_scaling(o); }; });
}

void add_profile_command(CLI::App& bench, Action& action) {
  CLI::App* pr = bench.add_subcommand(
      "profile", "A step's time by phase (lists, pairs, walls, integration), 2D and 3D (1 min)");
  add_common(pr);
  pr->add_option("--dims", o.dims, "Scenes by dimension: 2 (paper-2d), 3 (paper-3d) (default 2 3)")
      ->check(CLI::IsMember({2, 3}));
  add_window_options(pr, "Timed windows, each from the same state (default 3)",
                     "Threads inside a step, each count timed side by side (default 1), e.g. 1 2",
                     "Override a scene field, NAME=VALUE (repeatable), e.g. N=20000");
  pr->callback([&action] { action = [] { return bench::run_profile(o); }; });
}

void add_footprint_command(CLI::App& bench, Action& action) {
  CLI::App* fp = bench.add_subcommand(
      "footprint",
      "A pair's cost against the memory a step goes through: one settled 3D bed and copies of it "
      "side by side (the same pairs in the same order), the pair pass timed for each copy count "
      "and kernel (2.5 min: 2 min of fill; 3.3 min with --evict 64)");
  add_common(fp);
  fp->add_option("--copies", o.copies, "Copy counts, each timed (default 1 2 3 4 5)")
      ->check(CLI::Range(1, 64));
  fp->add_option("--steps", o.steps, "Steps timed for each copy count (default 200)")
      ->check(CLI::Range(10L, 1000000L));
  fp->add_option("--repeat", o.repeat,
                 "Rounds, every copy count and kernel taking turns (default 3)")
      ->check(CLI::Range(1, 20));
  fp->add_option("--evict", o.evict_mb,
                 "Also time every copy count and kernel with a buffer of this many MB read and "
                 "written before every step, outside the pair pass's clock, so that each step "
                 "starts with the bed's data out of the caches (default 0: none), e.g. 64")
      ->check(CLI::Range(0, 4096));
  fp->add_option("--set", o.sets,
                 "Override a field of the bed's scene (paper-3d with N=20000 W=10 "
                 "fill_placement=heap t_open=0.2 f=0), NAME=VALUE, e.g. N=5000");
  add_kernels_option(fp,
                     "3D pair kernels, each timed and its final positions compared with the "
                     "first's: scalar, lanes (default: the one runs use)");
  fp->callback([fp, &action] {
    if (fp->count("--steps") == 0) o.steps = 200;
    action = [] { return bench::run_footprint(o); };
  });
}

}  // namespace

void add_bench_command(CLI::App& app, Action& action) {
  CLI::App* b = app.add_subcommand(
      "bench",
      "Measure the numerics on this machine, on one thread unless --threads says otherwise\n"
      "(docs/performance.md): accuracy (time step and neighbour skin against a fine reference),\n"
      "impact (one collision against the analytic spring-dashpot), savings (each shortcut off and\n"
      "on), scaling (3D run cost against N), stress (hard scenes must end ok or unstable),\n"
      "profile (a step's time by phase), footprint (a pair's cost against the bed's memory),\n"
      "fcrit (the statistical f_crit on synthetic cells), groundtruth (the same on blocks of a\n"
      "DEM ground truth),\n"
      "early-stop (the early stop replayed on finished sweeps). Tables go to stdout; --out DIR\n"
      "also writes them with PNG plots and the raw numbers as JSON. The 3D pair law runs in\n"
      "AVX-512 lanes where the processor has them (the same results to the bit);\n"
      "HOPPERFLOW_PAIR_KERNEL=scalar or lanes in the environment chooses.");
  b->require_subcommand(1);
  CLI::App* acc = b->add_subcommand(
      "accuracy",
      "dt 0.25-4 us and skin 0.025-0.4 D against dt = 0.25 us, over seeds (about 6 min)");
  add_common(acc);
  acc->add_option("--seeds", o.seeds, "Seeds per setting (default 6)")->check(CLI::Range(2, 50));
  acc->add_option("--repeat", o.repeat, "Runs per skin for the cost (default 3)")
      ->check(CLI::Range(1, 20));
  acc->add_flag("--quick", o.quick,
                "dt 0.5-4 us only (reference 0.5 us), short: a smoke test of the bench");
  acc->callback([&action] { action = [] { return bench::run_accuracy(o); }; });
  CLI::App* imp = b->add_subcommand("impact",
                                    "A single pair and wall impact at dt 0.01-4 us against the "
                                    "analytic spring-dashpot (seconds)");
  add_common(imp);
  imp->callback([&action] { action = [] { return bench::run_impact(o); }; });
  CLI::App* sav =
      b->add_subcommand("savings", "Each shortcut off and on, side by side (about 10 min)");
  add_common(sav);
  sav->add_option("--repeat", o.repeat, "Pairs per shortcut (default 3)")->check(CLI::Range(1, 20));
  sav->add_flag("--quick", o.quick, "Fewer steps for the kernel comparison");
  sav->callback([&action] { action = [] { return bench::run_savings(o); }; });
  add_scaling_command(*b, action);
  CLI::App* fl = b->add_subcommand(
      "float", "What single-precision positions would lose in this scene (seconds)");
  add_common(fl);
  fl->callback([&action] { action = [] { return bench::run_float_check(o); }; });
  CLI::App* st = b->add_subcommand("stress",
                                   "Hard scenes (dt past the limit, stiff cohesion, fast "
                                   "vibration, dense fills, fast drops, 3D N = 5000)");
  add_common(st);
  st->add_flag("--quick", o.quick,
               "For ctest: the two large cases (the deep 2D fill and the 3D slab, 90 % of the "
               "time) are left out");
  st->callback([&action] { action = [] { return bench::run_stress(o); }; });
  add_profile_command(*b, action);
  add_footprint_command(*b, action);
  add_bench_fcrit_command(*b, action);
  add_bench_groundtruth_command(*b, action);
  add_bench_early_stop_command(*b, action);
}

}  // namespace hopperflow::cli
