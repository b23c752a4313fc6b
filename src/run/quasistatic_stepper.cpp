// The quasi-static stepper (stepper.hpp): equilibria along the path, dynamic episodes where
// equilibrium is lost.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <map>

#include "wetgrain/integrators/cvode_integrator.hpp"
#include "wetgrain/model/state_checks.hpp"
#include "wetgrain/system/mechanics_system.hpp"
#include "wetgrain/run/stepper.hpp"

#include "stepper_checkpoint.hpp"

namespace wetgrain::run {

namespace {

double wall_now() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

quasistatic::QuasiStaticOptions options_from(const Scene& scene) {
  quasistatic::QuasiStaticOptions o;
  o.residual_tolerance = scene.quantity("quasistatic.residual_tolerance");
  o.initial_increment = scene.quantity("quasistatic.initial_increment");
  o.min_increment = scene.quantity("quasistatic.min_increment");
  if (const double largest = scene.quantity("quasistatic.max_increment"); largest > 0.0) o.max_increment = largest;
  o.max_increment = std::max(o.max_increment, o.initial_increment);
  o.max_displacement = scene.quantity("quasistatic.max_displacement");
  const std::string floppy = scene.text("quasistatic.floppy");
  o.floppy = floppy == "fixed"  ? quasistatic::QuasiStaticOptions::Floppy::fixed
             : floppy == "none" ? quasistatic::QuasiStaticOptions::Floppy::none
                                : quasistatic::QuasiStaticOptions::Floppy::proximal;
  o.drag = scene.boolean("quasistatic.drag");
  o.newton_max_iterations = scene.integer("quasistatic.max_iterations");
  o.jacobian_refresh = scene.integer("quasistatic.jacobian_refresh");
  o.line_search = scene.boolean("quasistatic.line_search");
  o.ordering = wetgrain::ordering_named(scene.text("quasistatic.ordering"));
  o.linear_solver = wetgrain::linear_solver_named(scene.text("quasistatic.linear_solver"));
  const std::string hill = scene.text("quasistatic.hill_test");
  if (hill == "off") o.definiteness_max_unknowns = 0;
  o.definiteness_ends_advance = hill == "handover";
  return o;
}

}  // namespace

QuasiStaticStepper::QuasiStaticStepper(GranularModel& model, const LoadingPath& path, const Scene& scene,
                                       DynamicFactory dynamics)
    : model_(model), path_(path), options_(options_from(scene)), make_dynamics_(std::move(dynamics)),
      ke_threshold_(scene.quantity("equilibrium.kinetic_energy")),
      unbalanced_threshold_(scene.quantity("equilibrium.unbalanced_force")),
      check_interval_(scene.quantity("quasistatic.return_check_interval")),
      water_state_(model.settings.water_mode == WaterMode::liquid || model.settings.water_mode == WaterMode::full),
      flow_step_(scene.quantity("explicit.flow_time_step")),
      water_cvode_(scene.text("quasistatic.water") == "cvode"),
      water_change_(scene.quantity("quasistatic.water_change")),
      water_increment_(flow_step_),
      scene_(scene) {
  totals_.dynamics = scene.text("quasistatic.dynamics");
  totals_.linear_solver =
      quasistatic::uses_umfpack(options_.linear_solver, static_cast<int>(model.particles.size())) ? "umfpack" : "klu";
}

QuasiStaticStepper::~QuasiStaticStepper() = default;

bool QuasiStaticStepper::at_rest() const {
  return kinetic_energy(model_.particles) < ke_threshold_ && model_.unbalanced_force_ratio() < unbalanced_threshold_;
}

void QuasiStaticStepper::bank_solver() {
  if (!solver_) return;
  totals_.solver += solver_->stats();
  solver_.reset();
  equilibrated_ = false;
}

void QuasiStaticStepper::start_episode(double t, int segment, const std::string& reason) {
  bank_solver();
  dynamics_ = make_dynamics_(t);
  dynamics_->begin_segment(segment);
  episode_ = DynamicEpisode{};
  episode_.start = t;
  episode_.reason = reason;
  episode_wall_start_ = wall_now();
  ++totals_.episodes;
}

void QuasiStaticStepper::end_episode(double t) {
  dynamics_->end_segment(t);  // CVODE hands its state to the model
  RunStats seen;
  dynamics_->report(seen);
  episode_.end = t;
  episode_.steps = seen.steps;
  episode_.wall_seconds = wall_now() - episode_wall_start_;
  totals_.dynamic_steps += seen.steps;
  totals_.dynamic_simulated_time += t - episode_.start;
  totals_.dynamic_wall_seconds += episode_.wall_seconds;
  if (totals_.log.size() < QuasiStaticRunStats::log_limit) totals_.log.push_back(episode_);
  if (seen.cvode) {
    if (!cvode_totals_) cvode_totals_ = CvodeRunStats{};
    *cvode_totals_ += *seen.cvode;
  }
  dynamics_.reset();
}

double QuasiStaticStepper::advance_to(double t, double target, int segment, Controls& controls,
                                      const std::function<bool()>& stop_requested) {
  const auto path_controls = [this, segment](double time) { return path_.at(time, segment); };
  // A stop by signal is the driver's, at output rows; an interval that has run for a while without
  // reaching its row (increments and water advances crawling) also stops between increments
  // (stop_after_grace); a run resumed from there continues from that state.
  const std::function<bool()> stop_between_increments = stop_after_grace(stop_requested);
  while (true) {
    if (dynamics_) {
      // A dynamic episode, checked every return_check_interval for the way back.
      const double next = std::min(target, t + check_interval_);
      // The explicit scheme stops between its steps, CVODE inside an interval that has run for a
      // while (stop_after_grace); either returns the time it reached.
      bool stopped = false;
      t = dynamics_->advance_to(t, next, segment, controls, [&]() { return stopped = stop_requested(); });
      if (stopped) return t;
      const bool reached = next >= target;
      if (at_rest()) {
        ++totals_.return_attempts;
        solver_ = std::make_unique<quasistatic::QuasiStaticSolver>(model_, options_, t);
        const Controls here = path_controls(t);
        if (solver_->equilibrate(here).status == quasistatic::AdvanceResult::Status::reached) {
          end_episode(t);
          equilibrated_ = true;
          model_.apply_controls(here);
          controls = here;
          if (reached) return t;
          continue;
        }
        ++totals_.returns_refused;
        bank_solver();
        // The failed solve may have been left mid-way: the model still holds the dynamic state
        // (the solver commits only converged increments).
      }
      if (reached) return t;
      continue;
    }
    if (!solver_) solver_ = std::make_unique<quasistatic::QuasiStaticSolver>(model_, options_, t);
    if (!equilibrated_) {
      const quasistatic::AdvanceResult r = solver_->equilibrate(path_controls(t));
      if (r.status != quasistatic::AdvanceResult::Status::reached) {
        start_episode(t, segment, r.reason);
        continue;
      }
      equilibrated_ = true;
    }
    if (t >= target) break;
    // Water as state (liquid and full modes), staggered: the water moves with the grains held --
    // by CVODE (quasistatic.water = cvode) or by the paper's flow scheme over one flow step, on
    // the grid n x flow_step (no drift from summing them) -- then the mechanics follow to the
    // increment's end at the new meniscus volumes.
    double until = target;
    if (water_state_ && water_cvode_) {
      // The water's increment grows (at most twice) while a meniscus's water changes by less than
      // quasistatic.water_change over it, and shrinks where it changes by more.
      until = std::min(target, t + std::min(water_increment_, options_.max_increment));
      const double change = advance_water(t, until, segment);
      const double factor = std::clamp(0.9 * water_change_ / std::max(change, 1e-300), 0.5, 2.0);
      const double next = (until - t) * factor;
      water_increment_ = until < target || factor < 1.0 ? next : std::max(water_increment_, next);
      solver_->water_changed();
    } else if (water_state_) {
      double n = std::floor(t / flow_step_);
      while (n * flow_step_ <= t * (1.0 + 1e-12)) n += 1.0;
      until = std::min(target, n * flow_step_);
      model_.explicit_water_step(until - t, path_.at(until, segment).suction);
      solver_->water_changed();
    }
    const quasistatic::AdvanceResult r = solver_->advance(until, path_controls);
    t = r.t;
    if (r.status == quasistatic::AdvanceResult::Status::reached) {
      if (t >= target || stop_between_increments()) break;
      continue;
    }
    start_episode(t, segment, r.reason);
  }
  controls = path_controls(t);
  model_.apply_controls(controls);
  return t;
}

// The water alone over [t, until]: CVODE on the MechanicsSystem with the grains held
// (grains_frozen), its events (rupture as a meniscus drains, flooding, draining) handled as in
// the dynamics; the state goes back to the model at `until`.
double QuasiStaticStepper::advance_water(double t, double until, int segment) {
  const double wall = wall_now();
  const LoadingPath& path = path_;
  // The pores follow the bonds the mechanics left (flooding, submerging, draining, as at an event
  // of the dynamics), and pending menisci take their water, at the suction of now.
  const double suction = path.at(t, segment).suction;
  if (model_.pore_field.built()) model_.pore_water_step(0.0, suction);
  model_.settle_water(suction);
  // The water each meniscus holds now, by pair (the system rebuilds the neighbour list).
  std::map<std::pair<int, int>, double> before;
  double largest = 0.0;
  for (const Contact& c : model_.contacts) {
    if (c.has_meniscus && c.meniscus_volume > 0.0) {
      before[{c.i, c.j}] = c.meniscus_volume;
      largest = std::max(largest, c.meniscus_volume);
    }
  }
  MechanicsSystem system(
      model_, [&path, segment](double time) { return path.at(time, segment); }, scene_.quantity("cvode.atol_position"),
      true);
  CvodeOptions o;
  o.rtol = scene_.quantity("cvode.rtol");
  {
    CvodeIntegrator cvode(system, o, t);
    cvode.advance_to(until);
    totals_.water.totals += cvode.stats();
    system.set_state(until, cvode.state());
  }
  totals_.water.events += system.event_counts();
  ++totals_.water_advances;
  // The largest relative change of a meniscus's water (of those holding more than a thousandth of
  // the largest: a nearly empty one's relative change says nothing about the step).
  double change = 0.0;
  for (const Contact& c : model_.contacts) {
    const auto it = before.find({c.i, c.j});
    const double now = c.has_meniscus ? c.meniscus_volume : 0.0;
    const double was = it == before.end() ? 0.0 : it->second;
    const double scale = std::max(was, 1e-3 * largest);
    if (scale > 0.0) change = std::max(change, std::fabs(now - was) / scale);
  }
  totals_.water_wall_seconds += wall_now() - wall;
  return change;
}

void QuasiStaticStepper::begin_segment(int segment) {
  if (dynamics_) {
    dynamics_->begin_segment(segment);
    return;
  }
  const GranularModel::SaturationChanges changes = saturation_rule_at_segment(model_, path_, segment);
  if (changes.submerged + changes.formed > 0) bank_solver();  // the histories are read again
  if (solver_) solver_->new_segment();
}

void QuasiStaticStepper::end_segment(double t) {
  if (dynamics_) dynamics_->end_segment(t);
}

long QuasiStaticStepper::steps() const {
  return totals_.solver.increments + (solver_ ? solver_->stats().increments : 0) + totals_.dynamic_steps +
         (dynamics_ ? dynamics_->steps() : 0);
}

QuasiStaticRunStats QuasiStaticStepper::current() const {
  QuasiStaticRunStats q = totals_;
  if (solver_) q.solver += solver_->stats();
  if (dynamics_) {
    DynamicEpisode live = episode_;
    live.steps = dynamics_->steps();
    live.wall_seconds = wall_now() - episode_wall_start_;
    q.dynamic_steps += live.steps;
    q.dynamic_wall_seconds += live.wall_seconds;
    if (q.log.size() < QuasiStaticRunStats::log_limit) q.log.push_back(live);
  }
  return q;
}

void QuasiStaticStepper::report(RunStats& stats) const {
  const QuasiStaticRunStats q = current();
  RunStats dynamic;
  if (dynamics_) dynamics_->report(dynamic);
  stats.steps = q.solver.increments + q.dynamic_steps;
  // The ended episodes' right-hand sides: CVODE counts its own; the explicit scheme takes one a step.
  const long ended_rhs = cvode_totals_ ? cvode_totals_->totals.rhs_evaluations : totals_.dynamic_steps;
  stats.rhs_evaluations = q.solver.residual_evaluations + ended_rhs + dynamic.rhs_evaluations;
  stats.quasistatic = q;
  if (cvode_totals_ || dynamic.cvode) {
    CvodeRunStats c = cvode_totals_.value_or(CvodeRunStats{});
    if (dynamic.cvode) c += *dynamic.cvode;
    stats.cvode = c;
  }
}

void QuasiStaticStepper::prepare_checkpoint(double t) {
  if (dynamics_) dynamics_->prepare_checkpoint(t);
}

void QuasiStaticStepper::save(io::CheckpointData& d) const {
  QuasiStaticRunStats q = totals_;
  if (solver_) q.solver += solver_->stats();
  d.put_ints("quasistatic.counts", count_ints(q.solver, quasistatic::quasistatic_count_fields()));
  d.put_ints("quasistatic.episode_counts", {q.episodes, q.dynamic_steps, q.return_attempts, q.returns_refused});
  d.put_doubles("quasistatic.values", {q.solver.smallest_increment, q.solver.largest_increment,
                                       q.solver.largest_balancing_moment, q.solver.wall_seconds,
                                       q.dynamic_simulated_time, q.dynamic_wall_seconds});
  std::vector<double> log_values;
  std::vector<long long> log_steps;
  for (std::size_t k = 0; k < q.log.size(); ++k) {
    log_values.insert(log_values.end(), {q.log[k].start, q.log[k].end, q.log[k].wall_seconds});
    log_steps.push_back(q.log[k].steps);
    d.put_text("quasistatic.log_reason." + std::to_string(k), q.log[k].reason);
  }
  for (std::size_t k = 0; k < q.solver.reasons.size(); ++k)
    d.put_text("quasistatic.reason." + std::to_string(k), q.solver.reasons[k]);
  d.put_int("quasistatic.reasons", static_cast<long long>(q.solver.reasons.size()));
  d.put_doubles("quasistatic.log_values", log_values);
  d.put_ints("quasistatic.log_steps", log_steps);
  d.put_int("quasistatic.in_episode", dynamics_ ? 1 : 0);
  if (dynamics_) {
    d.put_doubles("quasistatic.episode", {episode_.start, wall_now() - episode_wall_start_});
    d.put_text("quasistatic.episode_reason", episode_.reason);
    dynamics_->save(d);
  }
  d.put_ints("quasistatic.water_advances", {q.water_advances});
  d.put_doubles("quasistatic.water_values", {q.water_wall_seconds, water_increment_});
  put_cvode_run_stats(d, "quasistatic.water", q.water);
  d.put_int("quasistatic.has_cvode", cvode_totals_ ? 1 : 0);
  if (cvode_totals_) put_cvode_run_stats(d, "quasistatic.cvode", *cvode_totals_);
}

void QuasiStaticStepper::restore(const io::CheckpointData& c) {
  set_counts(totals_.solver, quasistatic::quasistatic_count_fields(), c.ints("quasistatic.counts"), "quasistatic.counts");
  const std::vector<long long> episodes = c.ints("quasistatic.episode_counts", 4);
  totals_.episodes = static_cast<long>(episodes[0]);
  totals_.dynamic_steps = static_cast<long>(episodes[1]);
  totals_.return_attempts = static_cast<long>(episodes[2]);
  totals_.returns_refused = static_cast<long>(episodes[3]);
  const std::vector<double> v = c.doubles("quasistatic.values", 6);
  totals_.solver.smallest_increment = v[0];
  totals_.solver.largest_increment = v[1];
  totals_.solver.largest_balancing_moment = v[2];
  totals_.solver.wall_seconds = v[3];
  totals_.dynamic_simulated_time = v[4];
  totals_.dynamic_wall_seconds = v[5];
  totals_.solver.reasons.clear();
  for (long long k = 0; k < c.integer("quasistatic.reasons"); ++k)
    totals_.solver.reasons.push_back(c.text("quasistatic.reason." + std::to_string(k)));
  const std::vector<long long> log_steps = c.ints("quasistatic.log_steps");
  const std::vector<double> log_values = c.doubles("quasistatic.log_values", static_cast<long>(3 * log_steps.size()));
  totals_.log.clear();
  for (std::size_t k = 0; k < log_steps.size(); ++k) {
    DynamicEpisode e;
    e.start = log_values[3 * k];
    e.end = log_values[3 * k + 1];
    e.wall_seconds = log_values[3 * k + 2];
    e.steps = static_cast<long>(log_steps[k]);
    e.reason = c.text("quasistatic.log_reason." + std::to_string(k));
    totals_.log.push_back(e);
  }
  totals_.water_advances = static_cast<long>(c.ints("quasistatic.water_advances", 1)[0]);
  const std::vector<double> water = c.doubles("quasistatic.water_values", 2);
  totals_.water_wall_seconds = water[0];
  water_increment_ = water[1];
  totals_.water = read_cvode_run_stats(c, "quasistatic.water");
  cvode_totals_.reset();
  if (c.integer("quasistatic.has_cvode") != 0) cvode_totals_ = read_cvode_run_stats(c, "quasistatic.cvode");
  solver_.reset();
  equilibrated_ = false;
  if (c.integer("quasistatic.in_episode") != 0) {
    const std::vector<double> e = c.doubles("quasistatic.episode", 2);
    episode_ = DynamicEpisode{};
    episode_.start = e[0];
    episode_.reason = c.text("quasistatic.episode_reason");
    episode_wall_start_ = wall_now() - e[1];
    dynamics_ = make_dynamics_(episode_.start);
    dynamics_->restore(c);
  }
}

// A checkpoint is a restart of the continuation: a new solver from the model's state (a resumed
// run makes the same one from the checkpoint).
void QuasiStaticStepper::after_checkpoint() {
  if (dynamics_) {
    dynamics_->after_checkpoint();
    return;
  }
  bank_solver();
}

// Exact equilibria: every committed state is one. Overdamped increments (and dynamic episodes):
// the driver's criterion, on the increments' velocities and net forces, as for the dynamics.
std::optional<bool> QuasiStaticStepper::at_equilibrium() const {
  if (dynamics_ || options_.drag) return std::nullopt;
  return true;
}

}  // namespace wetgrain::run
