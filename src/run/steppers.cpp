// The explicit and CVODE steppers (stepper.hpp).
#include <algorithm>
#include <chrono>
#include <cmath>
#include <stdexcept>

#include "wetgrain/run/stepper.hpp"

#include "wetgrain/integrators/ida_integrator.hpp"

#include "stepper_checkpoint.hpp"

namespace wetgrain::run {

void put_cvode_run_stats(io::CheckpointData& d, const std::string& prefix, const CvodeRunStats& s) {
  d.put_ints(prefix + ".totals", count_ints(s.totals, cvode_count_fields()));
  d.put_double(prefix + ".wall_seconds", s.totals.wall_seconds);
  d.put_ints(prefix + ".carried_counts", count_ints(s.events, event_count_fields()));
  d.put_doubles(prefix + ".carried_worst", {s.events.worst_event_water_change, s.events.worst_event_air_change});
  d.put_int(prefix + ".carried_refreshes", s.pore_geometry_refreshes);
  d.put_ints(prefix + ".saturation_rule", {s.menisci_submerged, s.menisci_formed});
}

CvodeRunStats read_cvode_run_stats(const io::CheckpointData& c, const std::string& prefix) {
  CvodeRunStats s;
  set_counts(s.totals, cvode_count_fields(), c.ints(prefix + ".totals"), prefix + ".totals");
  s.totals.wall_seconds = c.real(prefix + ".wall_seconds");
  set_counts(s.events, event_count_fields(), c.ints(prefix + ".carried_counts"), prefix + ".carried_counts");
  const std::vector<double> worst = c.doubles(prefix + ".carried_worst", 2);
  s.events.worst_event_water_change = worst[0];
  s.events.worst_event_air_change = worst[1];
  s.pore_geometry_refreshes = static_cast<long>(c.integer(prefix + ".carried_refreshes"));
  const std::vector<long long> rule = c.ints(prefix + ".saturation_rule", 2);
  s.menisci_submerged = rule[0];
  s.menisci_formed = rule[1];
  return s;
}

std::function<bool()> stop_after_grace(const std::function<bool()>& stop_requested) {
  using Clock = std::chrono::steady_clock;
  const Clock::time_point start = Clock::now();
  return [start, &stop_requested]() {
    return std::chrono::duration<double>(Clock::now() - start).count() > stop_inside_interval_after_seconds &&
           stop_requested();
  };
}

GranularModel::SaturationChanges saturation_rule_at_segment(GranularModel& model, const LoadingPath& path, int k) {
  if (model.settings.water_mode != WaterMode::uniform || k >= path.segment_count()) return {};
  const double highest = std::max(path.at(path.start_time(k), k).suction, path.at(path.end_time(k), k).suction);
  return model.apply_saturation_rule(highest > model.settings.saturation_suction);
}

// --- the explicit scheme ---

ExplicitStepper::ExplicitStepper(GranularModel& model, const LoadingPath& path, double time_step,
                                 const ExplicitOptions& options, long flow_every, double critical_step, double origin)
    : model_(model), path_(path), scheme_(model, time_step, options), dt_(time_step), flow_every_(flow_every),
      water_state_(model.settings.water_mode == WaterMode::liquid || model.settings.water_mode == WaterMode::full),
      origin_(origin) {
  scheme_.reported_critical_step = critical_step;
}

double ExplicitStepper::advance_to(double t, double target, int segment, Controls& controls,
                                   const std::function<bool()>& stop_requested) {
  while (t < target - 0.5 * dt_) {
    controls = path_.at(t, segment);
    model_.apply_controls(controls);
    scheme_.step(t);
    t = origin_ + static_cast<double>(scheme_.steps()) * dt_;  // on the step grid, no drift from summing
    // The paper's flow scheme at its own, larger step, interleaved with the mechanics.
    if (water_state_ && scheme_.steps() % flow_every_ == 0) {
      const double boundary_suction = path_.at(t, segment).suction;
      model_.explicit_water_step(static_cast<double>(flow_every_) * dt_, boundary_suction);
    }
    if (stop_requested()) break;
  }
  return t;
}

void ExplicitStepper::report(RunStats& stats) const {
  stats.steps = scheme_.steps();
  stats.rhs_evaluations = scheme_.force_evaluations();
}

void ExplicitStepper::save(io::CheckpointData& data) const { data.put_int("run.explicit_steps", scheme_.steps()); }

void ExplicitStepper::restore(const io::CheckpointData& data) {
  scheme_.restore_steps(static_cast<long>(data.integer("run.explicit_steps")));
}

// --- CVODE ---

CvodeStepper::CvodeStepper(GranularModel& model, const LoadingPath& path, const Scene& scene, const int& segment,
                           bool inertia_free)
    : model_(model), path_(path), scene_(scene), segment_(segment), inertia_free_(inertia_free) {
  options_.rtol = scene.quantity("cvode.rtol");
  options_.max_step = scene.quantity("cvode.max_step");
  options_.restart_step_fraction = scene.quantity("cvode.restart_step_fraction");
  options_.delta_gamma_max_setup = scene.quantity("cvode.setup_gamma_change");
  options_.max_order = static_cast<int>(scene.integer("cvode.max_order"));
  options_.stability_limit_detection = scene.boolean("cvode.stability_limit_detection");
  options_.umfpack = CvodeStepper::umfpack_by_choice(scene.text("cvode.linear_solver"), model.particles.count());
  const std::string refine = scene.text("cvode.refine_solves");
  const WaterMode mode = model.settings.water_mode;
  options_.refine_solves = refine == "true" || (refine == "auto" && (mode == WaterMode::liquid || mode == WaterMode::full));
  make_system();
}

CvodeStepper::~CvodeStepper() = default;

bool CvodeStepper::umfpack_by_choice(const std::string& choice, int grains) {
  // The names are the quasi-static solver's (quasistatic.linear_solver); the threshold is CVODE's own.
  using LinearSolver = NewtonOptions::LinearSolver;
  LinearSolver named = LinearSolver::automatic;
  try {
    named = wetgrain::linear_solver_named(choice);
  } catch (const std::invalid_argument& e) {
    throw std::invalid_argument(std::string("cvode.linear_solver = ") + e.what());
  }
  return named == LinearSolver::umfpack || (named == LinearSolver::automatic && grains > umfpack_above_grains);
}

// The implicit system, made from the model: at the start, and again after every checkpoint.
void CvodeStepper::make_system() {
  const LoadingPath& path = path_;
  const int& segment = segment_;
  system_ = std::make_unique<MechanicsSystem>(
      model_, [&path, &segment](double time) { return path.at(time, segment); }, scene_.quantity("cvode.atol_position"));
  if (scene_.text("cvode.water_jacobian") == "volumes") system_->set_water_jacobian(MechanicsSystem::WaterJacobian::volumes);
  system_->set_friction_relaxation(scene_.quantity("cvode.friction_relaxation_time"));
  system_->set_normal_branch_by_state(
      MechanicsSystem::normal_branch_by_state(scene_.text("cvode.normal_branch"), model_.particles.count(), inertia_free_));
  system_->set_continue_after_switches(!scene_.boolean("cvode.restart_after_switches"));
  system_->set_pore_refresh_water_fraction(scene_.quantity("cvode.pore_refresh_water_fraction"));
  if (scene_.quantity("cvode.pore_refresh_distance") > 0.0) {
    system_->set_pore_refresh_distance(scene_.quantity("cvode.pore_refresh_distance"));
  }
}

double CvodeStepper::advance_to(double t, double target, int segment, Controls& controls,
                                const std::function<bool()>& stop_requested) {
  if (!cvode_) {
    system_->refresh_friction_modes(t);  // a friction changed at the breakpoint (path segment)
    if (inertia_free_) {
      IdaOptions o;
      o.common = options_;
      o.common.restart_step_fraction = scene_.quantity("cvode.ida_restart_step_fraction");
      cvode_ = std::make_unique<IdaIntegrator>(*system_, o, t);
    } else {
      cvode_ = std::make_unique<CvodeIntegrator>(*system_, options_, t);
    }
  }
  // Asked before every evaluation of the right-hand side, once the interval has run for a while
  // (stop_after_grace): the integrator then returns at its last completed step.
  cvode_->set_interrupt(stop_after_grace(stop_requested));
  const AdvanceResult result = cvode_->advance_to(target);
  cvode_->set_interrupt(nullptr);  // the test refers to the caller's stop_requested
  const double reached = result == AdvanceResult::interrupted ? cvode_->time() : target;
  controls = path_.at(reached, segment);
  model_.apply_controls(controls);
  return reached;
}

// The saturation rule in the uniform mode, applied where a segment begins (the explicit contact
// law applies it at every step, src/model/contacts.cpp). The run refuses a path that crosses
// s_sat inside a ramp with CVODE (run_scene.cpp), so the rule holds through each segment.
void CvodeStepper::begin_segment(int k) {
  const GranularModel::SaturationChanges changes = saturation_rule_at_segment(model_, path_, k);
  totals_.menisci_submerged += changes.submerged;
  totals_.menisci_formed += changes.formed;
}

void CvodeStepper::bank_integrator(double t) {
  if (!cvode_) return;
  totals_.totals += cvode_->stats();
  system_->set_state(t, cvode_->state());
  cvode_.reset();
}

void CvodeStepper::bank_system() {
  totals_.events += system_->event_counts();
  totals_.pore_geometry_refreshes += system_->pore_refreshes();
}

// A path breakpoint changes the controls' slope: CVODE restarts there from the current state.
void CvodeStepper::end_segment(double t) { bank_integrator(t); }

long CvodeStepper::steps() const { return totals_.totals.steps + (cvode_ ? cvode_->stats().steps : 0); }

void CvodeStepper::report(RunStats& stats) const {
  CvodeRunStats all = totals_;
  if (cvode_) all.totals += cvode_->stats();
  all.events += system_->event_counts();
  all.pore_geometry_refreshes += system_->pore_refreshes();
  stats.steps = all.totals.steps;
  stats.rhs_evaluations = all.totals.rhs_evaluations;
  all.normal_branch = system_->branch_read_from_state() ? "error_control" : "events";
  all.linear_solver = options_.umfpack ? "umfpack" : "klu";
  stats.cvode = all;
}

// A checkpoint is a re-initialisation: the state goes back to the model, from which the system
// is made again afterwards (after_checkpoint).
void CvodeStepper::prepare_checkpoint(double t) {
  bank_integrator(t);
  bank_system();
}

void CvodeStepper::save(io::CheckpointData& d) const { put_cvode_run_stats(d, "cvode", totals_); }

void CvodeStepper::restore(const io::CheckpointData& c) { totals_ = read_cvode_run_stats(c, "cvode"); }

std::unique_ptr<Stepper> make_dynamic_stepper(const std::string& kind, GranularModel& model, const LoadingPath& path,
                                              const Scene& scene, const int& segment, double time_step,
                                              const ExplicitOptions& options, double critical_step, double origin) {
  if (kind == "cvode" || kind == "ida") return std::make_unique<CvodeStepper>(model, path, scene, segment, kind == "ida");
  const long flow_every = std::max(1L, std::lround(scene.quantity("explicit.flow_time_step") / time_step));
  return std::make_unique<ExplicitStepper>(model, path, time_step, options, flow_every, critical_step, origin);
}

std::unique_ptr<Stepper> make_stepper(GranularModel& model, const LoadingPath& path, const Scene& scene,
                                      const int& segment, double time_step, const ExplicitOptions& options,
                                      double critical_step) {
  const std::string kind = scene.text("integrator");
  if (kind != "quasistatic") {
    return make_dynamic_stepper(kind, model, path, scene, segment, time_step, options, critical_step, 0.0);
  }
  const std::string dynamics = scene.text("quasistatic.dynamics");
  return std::make_unique<QuasiStaticStepper>(
      model, path, scene, [&model, &path, &scene, &segment, time_step, options, critical_step, dynamics](double origin) {
        return make_dynamic_stepper(dynamics, model, path, scene, segment, time_step, options, critical_step, origin);
      });
}

}  // namespace wetgrain::run
