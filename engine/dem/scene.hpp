// A DEM scene: the vibrated wedge hopper of paper section 3 (Fig 5, Tables 2 and 3) as a plain
// struct with the paper's 2D values as defaults. SI units throughout; the JSON edge
// (engine/io/scene_json.hpp, schemas/scene.schema.json) converts lengths given in D.
#pragma once

#include <cstdint>
#include <numbers>
#include <optional>
#include <string>

namespace hopperflow::dem {

// Where the fill's sites enter: at the top of the hopper (the paper's rows falling under
// gravity), or one row spacing above the highest particle within a diameter of the site.
enum class FillPlacement { top, heap };
const char* to_string(FillPlacement p);

// Where a vibrator's surface stands before it starts, and so how it starts (walls.hpp):
// protruding A into the hopper, then r = R_vib + A sin (SPEC section 3); or flush with the wall,
// then r = R_vib - A cos, the same oscillation entered from its innermost point at rest.
enum class VibratorRest { protruding, flush };
const char* to_string(VibratorRest r);

struct Scene {
  int dim = 2;  // 2: spheres in the x-z plane rotating about y; 3: a slab of depth W

  // Hopper (paper Fig 5): a wedge whose walls meet the orifice of width B at z = 0.
  double alpha = 30.0 * std::numbers::pi / 180.0;  // half-angle from the vertical, rad
  double B = 18e-4;                                // orifice width, m
  double W = 5e-4;           // depth in y (3D only), m; flat cohesionless front/back walls
  double wall_height = 0.0;  // height of the wedge walls above the orifice, m; 0: from the fill

  // Particles (Table 2): diameters from a normal distribution truncated to [d_min, d_max].
  int N = 500;
  double d_mean = 0.95e-4;    // m
  double d_sigma = 0.025e-4;  // m
  double d_min = 0.9e-4;      // m
  double d_max = 1.0e-4;      // m; the length unit D of the paper
  double rho = 900.0;         // particle density, kg/m^3

  // Contact law (eqs 13-16, Table 2).
  double k_n = 10.0;              // normal stiffness, N/m
  double k_na = 0.25;             // cohesive stiffness, N/m (particle-particle only)
  double cohesion_range = 0.01;   // r_c as a fraction of the pair's mean radius
  double c_n = 5e-5;              // normal damping, N s/m (particles and walls)
  std::optional<double> k_t;      // tangential stiffness, N/m; unset: tangential_stiffness()
  double mu = 0.53;               // particle-particle friction
  std::optional<double> mu_wall;  // particle-wall friction; unset: wall_friction()

  // The derived defaults, in their one home: k_t = 2/7 k_n (the ratio of a Hertz-Mindlin pair
  // of equal Poisson ratio 0 and of the paper's choice), mu_wall = mu (Table 2).
  double tangential_stiffness() const { return k_t.value_or(2.0 / 7.0 * k_n); }
  double wall_friction() const { return mu_wall.value_or(mu); }
  // The Verlet skin, m: 0.2 D, or 0.05 D in 3D beds of kSmallSkinFromN particles or more, where
  // a pair-list entry beyond reach costs a branch the predictor cannot learn (docs/performance.md).
  // Any skin gives the same run to the bit.
  double neighbour_skin() const;

  // Vibrators (section 3.2): two circles (cylinders along y in 3D), one outside each wall,
  // centred R_vib - A from it at height h above the orifice; r(t) = R_vib + A sin(2 pi f (t -
  // t_vib)).
  bool vibrators = true;  // false: no vibrator bodies at all
  double R_vib = 1e-4;    // mean radius (at rest, protruding), m
  double A = 0.3e-4;      // amplitude, m
  double f = 70.0;        // frequency, Hz; 0: the vibrators stay at rest
  double h = 6e-4;        // height above the orifice, m
  VibratorRest vibrator_rest = VibratorRest::protruding;

  // Protocol (section 3.2): fill and settle, open the gate, start vibration, end.
  double t_open = 0.05;  // s
  double t_vib = 0.10;   // s
  double t_end = 0.40;   // s
  double dt = 1e-6;      // time step, s
  double g = 9.81;       // m/s^2
  std::uint64_t seed = 1;

  // Fill (section 3.2): rows enter at the top of the hopper moving down at this speed, m/s; a
  // row's sites are tried every fill_interval, s. Placement heap puts each site just above the
  // particles beneath it instead of at the top (a gentle fill, docs/dem.md).
  double fill_speed = 0.1;
  double fill_interval = 2e-5;
  FillPlacement fill_placement = FillPlacement::top;

  // Numerics and bookkeeping.
  std::optional<double> skin;    // Verlet skin, m; unset: neighbour_skin()
  double overlap_limit = 0.1;    // largest overlap / radius before a run is called unstable
  double remove_below = 5e-4;    // particles this far below the orifice are discharged, m
  double count_interval = 1e-4;  // discharge counted (and t10, t50, t90 resolved) every, s
  double curve_interval = 1e-3;  // sampling of the discharge curve, s
  bool force_dt = false;         // run even if dt exceeds the stability estimate
  // A run ends once this fraction of the particles has discharged (1: when the hopper is
  // empty); a sweep stops at its class threshold, after which the class cannot change.
  double stop_fraction = 1.0;
};

// What the engine computes, numbered: a sweep's hash includes it, so a database written by an
// earlier engine is recognised as made by it (sweeps::physics_version_of) and not resumed.
// 2: the dashpot at the velocity of the force time, vibrators touching only inside the hopper,
// the protocol in seconds, escapes counted. 3: a vibrator's flat faces at rest and its corners
// sliding, instead of dilating with the disc (vibrated runs only; unvibrated runs are the same).
inline constexpr int kPhysicsVersion = 3;

// From this many particles a 3D scene that leaves the skin unset gets the small one (0.05 D).
inline constexpr int kSmallSkinFromN = 10000;

// What a run of this scene carries of its vibration, stopped at t_stop (s): Gamma = A (2 pi f)^2 /
// g, the peak surface speed 2 pi A f (m/s) and the cycles f (t_stop - t_vib) (none before t_vib);
// all 0 when f or A is 0 (the vibrators at rest).
struct VibrationMeasures {
  double gamma = 0.0, peak_speed = 0.0, cycles = 0.0;
};
VibrationMeasures vibration_measures(const Scene& scene, double t_stop);

// Throws InputError (field and rule) unless the scene is physically meaningful.
void validate(const Scene& scene);

// Contact time (s) and restitution of the linear spring-dashpot between two particles of mass
// m1, m2 (m2 = infinity: a wall), without cohesion: the analytic oracle of the validation tests.
struct SpringDashpot {
  double contact_time = 0.0;  // s
  double restitution = 0.0;
  double omega0 = 0.0;  // undamped angular frequency, rad/s
  double zeta = 0.0;    // damping ratio
};
SpringDashpot spring_dashpot(double k_n, double c_n, double m_eff);

// Height of the settled fill above the orifice estimated from N at a loose solid fraction
// (0.55 by area in 2D, 0.40 by volume in 3D), m.
double estimated_fill_height(const Scene& scene);

// The wall height when the scene leaves it to N: the estimated fill height plus 3 D, m.
double auto_wall_height(const Scene& scene);

// Mass of the lightest particle the scene can contain, kg.
double lightest_mass(const Scene& scene);

// Largest stable step (s): the limit of the integrator as implemented (leap-frog with the
// dashpot at the predicted velocity) on the stiffest modes of a contact between two of the
// lightest particles, the damped normal spring and the undamped tangential one.
double stable_time_step(const Scene& scene);

}  // namespace hopperflow::dem
