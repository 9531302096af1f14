// Paper scenarios and the in-process closed loop.
#include "ecodrive_sil/scenario.hpp"

#include <cmath>
#include <cstdio>
#include <limits>
#include <memory>

namespace ecodrive::sil {

Scenario no_cutin_scenario(const ModelParams& params, double plant_delay_s) {
  Scenario sc;
  sc.name = "no_cutin";
  sc.params = params;
  sc.params.powertrain.delay_s = plant_delay_s;
  const double h0 = 95.0;  // h^0(0), table tab:scenario
  sc.traffic.push_back(VehicleInit{2, VehicleState{sc.ego0.s + h0 + params.geometry.length_m, 16.0, 0.0}});
  return sc;
}

namespace {

bool boxes_overlap(const Geometry& g, const VehicleState& a, const VehicleState& b) {
  return std::fabs(a.s - b.s) < g.length_m && std::fabs(a.l - b.l) < g.width_m;
}

}  // namespace

bool run_closed_loop(const Scenario& sc, const ControllerConfig& ctrl_cfg, RunResult& out, std::string& error,
                     const StepObserver& observer) {
  out = RunResult{};
  if (sc.with_cutin) {
    error = "run_closed_loop: cut-in scenarios need the cut-in agent (not in this build)";
    return false;
  }
  auto ctrl = std::make_unique<Controller>();
  if (!controller_init(*ctrl, ctrl_cfg)) {
    error = "run_closed_loop: controller_init rejected the configuration";
    return false;
  }
  EgoPlant plant;
  if (!plant_reset(plant, sc.params.powertrain, sc.ego0, sc.dt_s)) {
    error = "run_closed_loop: plant delay exceeds the delay line capacity";
    return false;
  }
  std::vector<VehicleInit> traffic = sc.traffic;
  const Geometry& g = sc.params.geometry;
  out.samples.reserve(static_cast<std::size_t>(sc.steps));
  out.inputs.reserve(static_cast<std::size_t>(sc.steps));

  for (int k = 0; k < sc.steps; ++k) {
    const double t = sc.dt_s * k;
    ControllerInput in{};
    in.t_s = t;
    in.ego = plant.x;
    for (const VehicleInit& v : traffic) {
      if (in.n_objects >= kMaxObjects) { break; }
      in.objects[in.n_objects++] = TrackedObject{v.x, v.id, true};
    }
    ControllerOutput cmd{};
    controller_step(*ctrl, in, cmd);
    out.inputs.push_back(in);
    if (observer) { observer(*ctrl, in, cmd); }

    StepRecord r;
    r.t = t;
    r.ego_s = plant.x.s;
    r.ego_v = plant.x.v;
    r.accel_command = cmd.accel_command;
    r.powertrain_command = cmd.powertrain_command;
    r.predecessor_id = cmd.predecessor_id;
    r.headway = std::numeric_limits<double>::quiet_NaN();
    for (const VehicleInit& v : traffic) {
      if (v.id == cmd.predecessor_id) { r.headway = v.x.s - plant.x.s - g.length_m; }
      if (boxes_overlap(g, plant.x, v.x)) { r.overlap = true; }
    }
    r.p_leader = cmd.p_leader;
    r.mode = static_cast<int>(cmd.mode);
    r.sigma_mask = cmd.sigma_mask;
    r.qp_iterations = cmd.qp_nocutin.iterations;
    r.qp_status = static_cast<int>(cmd.qp_nocutin.status);
    r.qp2_iterations = cmd.qp_cutin.iterations;
    if (ctrl_cfg.kind != ControllerKind::kOvm && cmd.mode == ControlMode::kFallback) { ++out.qp_failures; }
    if (cmd.qp_nocutin.iterations > out.max_qp_iterations) { out.max_qp_iterations = cmd.qp_nocutin.iterations; }

    // Plant and traffic advance by one step (eqns simple_nonlin_dyn, vehicle_kinematics).
    plant_step(plant, sc.params.powertrain, cmd.powertrain_command, sc.dt_s);
    for (VehicleInit& v : traffic) { v.x = kinematics_step(v.x, VehicleInput{0.0, 0.0}, sc.dt_s); }
    r.ego_a = plant.last_applied_accel;
    r.energy = plant.energy_j_per_kg;
    if (!std::isnan(r.headway) && r.headway < out.min_headway) { out.min_headway = r.headway; }
    if (r.overlap) { ++out.overlap_samples; }
    out.samples.push_back(r);
  }
  out.energy = plant.energy_j_per_kg;
  return true;
}

bool write_csv(const RunResult& run, const std::string& path) {
  std::FILE* f = std::fopen(path.c_str(), "w");
  if (f == nullptr) { return false; }
  std::fprintf(f, "t,ego_s,ego_v,ego_a,accel_command,powertrain_command,headway,predecessor_id,"
                  "cutin_s,cutin_v,cutin_l,p_leader,mode,sigma_mask,qp_iterations,qp_status,"
                  "qp2_iterations,energy,overlap\n");
  for (const StepRecord& r : run.samples) {
    std::fprintf(f, "%.2f,%.6f,%.6f,%.6f,%.6f,%.6f,%.6f,%d,%.6f,%.6f,%.6f,%.6f,%d,%d,%d,%d,%d,%.6f,%d\n",
                 r.t, r.ego_s, r.ego_v, r.ego_a, r.accel_command, r.powertrain_command, r.headway,
                 r.predecessor_id, r.cutin_s, r.cutin_v, r.cutin_l, r.p_leader, r.mode, r.sigma_mask,
                 r.qp_iterations, r.qp_status, r.qp2_iterations, r.energy, r.overlap ? 1 : 0);
  }
  return std::fclose(f) == 0;
}

}  // namespace ecodrive::sil
