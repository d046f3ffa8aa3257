#include "io/result_json.hpp"

namespace hopperflow::io {

nlohmann::json result_json(const dem::RunResult& r) {
  auto opt = [](const std::optional<double>& v) {
    return v ? nlohmann::json(*v) : nlohmann::json(nullptr);
  };
  return {{"status", dem::to_string(r.status)},
          {"diagnostic", r.diagnostic},
          {"dim", r.dim},
          {"N", r.N},
          {"discharged", r.discharged},
          {"escaped", r.escaped},
          {"discharged_fraction", r.discharged_fraction},
          {"t10", opt(r.t10)},
          {"t50", opt(r.t50)},
          {"t90", opt(r.t90)},
          {"max_overlap_ratio", r.max_overlap_ratio},
          {"t_stop", r.t_stop},
          {"gamma", r.gamma},
          {"peak_speed", r.peak_speed},
          {"cycles", r.cycles},
          {"steps", r.steps},
          {"particle_steps", r.particle_steps},
          {"wall_seconds", r.wall_seconds},
          {"ns_per_particle_step", r.ns_per_particle_step},
          {"discharge_ns_per_particle_step", r.discharge_ns_per_particle_step},
          {"rebuilds", r.rebuilds},
          {"wall_height_m", r.wall_height},
          {"N_requested", r.N_requested},
          {"fill_complete", r.fill_complete},
          {"fill_settled", r.fill_settled},
          {"fill_max_speed", r.fill_max_speed},
          {"fill_kinetic_energy", r.fill_kinetic_energy},
          {"kinetic_energy", r.kinetic_energy}};
}

}  // namespace hopperflow::io
