#pragma once
// The steppers of a run: what advances the model along the loading path. The run driver
// (run_scene.hpp) owns the path, the outputs, the equilibrium test of holds and the checkpoints;
// a stepper owns its integrator and the statistics it adds. Three exist, the paper's explicit
// scheme, CVODE, and the quasi-static continuation with its dynamic episodes; each implements the
// same calls: advance to a time under the path's controls, the path's breakpoints, statistics,
// checkpoint and restore hooks, and its own answer to "is this hold at equilibrium?".
//
// The saturation and flooding life cycle (docs/theory/water_laws.md, section 10) is the model's,
// called by the steppers: in the uniform mode, GranularModel::apply_saturation_rule at each
// segment start (CVODE; the explicit contact law, src/model/contacts.cpp, applies the same rule
// at every step); in the liquid and full modes, GranularModel::explicit_water_step (films, then
// pores) every flow step (explicit), or the MechanicsSystem's events (CVODE).
#include <functional>
#include <memory>
#include <optional>
#include <string>

#include "wetgrain/integrators/cvode_integrator.hpp"
#include "wetgrain/integrators/explicit_scheme.hpp"
#include "wetgrain/io/checkpoint.hpp"
#include "wetgrain/io/scene_file.hpp"
#include "wetgrain/model/granular_model.hpp"
#include "wetgrain/model/loading_path.hpp"
#include "wetgrain/quasistatic/quasistatic_solver.hpp"
#include "wetgrain/run/run_stats.hpp"

namespace wetgrain::run {

// A stop asked for by a signal is taken at the driver's output rows where it can be, so that a
// run resumed from its checkpoint is the uninterrupted one (with the checkpoint's re-initialisation).
// An interval that has run for longer than this without reaching its row stops inside it instead:
// a signal is never ignored for long, even where one row is hours of work.
constexpr double stop_inside_interval_after_seconds = 5.0;

// stop_requested, asked only once stop_inside_interval_after_seconds of wall time have passed
// since this call (before that it answers false without asking).
std::function<bool()> stop_after_grace(const std::function<bool()>& stop_requested);

class Stepper {
 public:
  virtual ~Stepper() = default;
  // stats.json's "integrator".
  virtual std::string name() const = 0;
  // Advances the model from t towards `target` (within path segment `segment`) under the path's
  // controls; `controls` is left at the controls the outputs report for the state reached. Returns
  // the time reached: `target` (CVODE lands on it exactly), or the last point of the stepper's
  // grid before target + half a step (the explicit scheme). When `stop_requested()` turns true
  // between two steps the stepper returns there, early: the caller then checks t < target.
  virtual double advance_to(double t, double target, int segment, Controls& controls,
                            const std::function<bool()>& stop_requested) = 0;
  // A path segment begins (the run's start, or after a breakpoint) and ends at t (a breakpoint:
  // the controls' slope changes).
  virtual void begin_segment(int /*segment*/) {}
  virtual void end_segment(double /*t*/) {}
  // Steps taken so far (a resumed run counts those before its checkpoint).
  virtual long steps() const = 0;
  // Fills the stepper's part of the statistics (steps, rhs_evaluations and the integrator's own).
  virtual void report(RunStats& stats) const = 0;
  // Checkpoints: before one, the model must hold the whole state (CVODE hands its state back);
  // the stepper writes its counters into `data`; after it, it carries on. restore() reads what
  // save() wrote, in a resumed run, before the first advance.
  virtual void prepare_checkpoint(double /*t*/) {}
  virtual void save(io::CheckpointData& data) const = 0;
  virtual void restore(const io::CheckpointData& data) = 0;
  virtual void after_checkpoint() {}
  // Whether a hold has reached equilibrium by the stepper's own measure (a quasi-static stepper
  // knows it from its convergence); nullopt: the driver's dynamic criterion decides (kinetic
  // energy, unbalanced force and creep; docs/theory/mechanics.md, "Equilibrium of a hold").
  virtual std::optional<bool> at_equilibrium() const { return std::nullopt; }
};

// The paper's explicit scheme: the mechanics at the scene's step, and in the liquid and full modes
// the explicit flow scheme (films, then pores) every explicit.flow_time_step. Its grid is
// origin + n dt: origin 0 for a run, the hand-over's time for a quasi-static run's dynamic episode.
class ExplicitStepper : public Stepper {
 public:
  ExplicitStepper(GranularModel& model, const LoadingPath& path, double time_step, const ExplicitOptions& options,
                  long flow_every, double critical_step, double origin = 0.0);
  std::string name() const override { return "explicit"; }
  double advance_to(double t, double target, int segment, Controls& controls,
                    const std::function<bool()>& stop_requested) override;
  long steps() const override { return scheme_.steps(); }
  void report(RunStats& stats) const override;
  void save(io::CheckpointData& data) const override;
  void restore(const io::CheckpointData& data) override;

 private:
  GranularModel& model_;
  const LoadingPath& path_;
  ExplicitScheme scheme_;
  double dt_;
  long flow_every_;
  bool water_state_;
  double origin_;
};

// CVODE on the model's MechanicsSystem (`integrator = cvode`), or IDA on its inertia-free DAE
// (`integrator = ida`, ida_integrator.hpp: force balance algebraic, positions, contact history and
// water differential; the same cvode.* keys). One integrator per path segment (it restarts at
// every breakpoint), and a new system after every checkpoint (a re-initialisation, so that a
// resumed run is the run that went on from the checkpoint).
class CvodeStepper : public Stepper {
 public:
  // `segment` is the driver's current segment (the system's controls read the path with it).
  CvodeStepper(GranularModel& model, const LoadingPath& path, const Scene& scene, const int& segment,
               bool inertia_free = false);
  ~CvodeStepper() override;
  std::string name() const override { return inertia_free_ ? "ida" : "cvode"; }
  // cvode.linear_solver: whether the Newton matrix is factorised by UMFPACK (klu, umfpack, or
  // auto: above umfpack_above_grains grains; std::invalid_argument for another choice). CVODE on
  // the cost-scaling ramp (bench/cvode_lu.sh): even at 1 000 grains (within the noise), UMFPACK
  // 1.4 times faster at 1 500, 3.5 times at 10 000; KLU the faster below (benchmarks.md, "Session 16").
  static constexpr int umfpack_above_grains = 1000;
  static bool umfpack_by_choice(const std::string& choice, int grains);
  double advance_to(double t, double target, int segment, Controls& controls,
                    const std::function<bool()>& stop_requested) override;
  void begin_segment(int segment) override;
  void end_segment(double t) override;
  long steps() const override;
  void report(RunStats& stats) const override;
  void prepare_checkpoint(double t) override;
  void save(io::CheckpointData& data) const override;
  void restore(const io::CheckpointData& data) override;
  void after_checkpoint() override { make_system(); }

 private:
  void make_system();
  void bank_integrator(double t);  // the integrator's counters into the totals, its state into the model
  void bank_system();              // the system's event counts into the carried ones
  GranularModel& model_;
  const LoadingPath& path_;
  const Scene& scene_;
  const int& segment_;
  CvodeOptions options_;
  bool inertia_free_;
  std::unique_ptr<MechanicsSystem> system_;
  std::unique_ptr<ImplicitIntegrator> cvode_;
  CvodeRunStats totals_;  // of the integrators and systems already replaced
};

// The quasi-static integrator (`integrator = quasistatic`; docs/theory/integration.md, "The
// quasi-static integrator"): the path followed as a sequence of equilibria by
// quasistatic::QuasiStaticSolver (dry, uniform and liquid water modes; liquid water staggered: over
// each increment the water moves with the grains held -- by CVODE on the water's own equations
// and events, quasistatic.water = cvode, the increments sized by the water's relative change, or
// by the paper's flow scheme over one explicit.flow_time_step -- then the mechanics go to
// equilibrium at the new meniscus volumes). Where equilibrium is lost -- Newton
// failing at the smallest increment, or, with quasistatic.hill_test = handover, Hill's test -- the
// state goes to a dynamic stepper (quasistatic.dynamics: the explicit scheme or CVODE), a dynamic
// episode. Every quasistatic.return_check_interval of path time the episode checks the scene's
// equilibrium criterion (kinetic energy and unbalanced force below the [equilibrium] thresholds);
// where it holds, an equilibrium solve from the dynamic state is tried, and if it converges the
// path goes on quasi-statically from that equilibrium (velocities zero). A hold is at equilibrium
// whenever no episode runs. A checkpoint makes a new solver (as CVODE re-initialises), so that a
// resumed run is the run that went on.
class QuasiStaticStepper : public Stepper {
 public:
  // The dynamic stepper of an episode that starts at path time `origin`.
  using DynamicFactory = std::function<std::unique_ptr<Stepper>(double origin)>;
  QuasiStaticStepper(GranularModel& model, const LoadingPath& path, const Scene& scene, DynamicFactory dynamics);
  ~QuasiStaticStepper() override;
  std::string name() const override { return "quasistatic"; }
  double advance_to(double t, double target, int segment, Controls& controls,
                    const std::function<bool()>& stop_requested) override;
  void begin_segment(int segment) override;
  void end_segment(double t) override;
  long steps() const override;
  void report(RunStats& stats) const override;
  void prepare_checkpoint(double t) override;
  void save(io::CheckpointData& data) const override;
  void restore(const io::CheckpointData& data) override;
  void after_checkpoint() override;
  std::optional<bool> at_equilibrium() const override;

 private:
  bool at_rest() const;  // the scene's equilibrium criterion on the model's dynamic state
  void start_episode(double t, int segment, const std::string& reason);
  void end_episode(double t);
  void bank_solver();
  QuasiStaticRunStats current() const;  // totals with the live solver's and episode's counts
  // Liquid water from t to `until` with the grains held (quasistatic.water = cvode); returns the
  // largest relative change of a meniscus's water.
  double advance_water(double t, double until, int segment);
  GranularModel& model_;
  const LoadingPath& path_;
  quasistatic::QuasiStaticOptions options_;
  DynamicFactory make_dynamics_;
  std::unique_ptr<quasistatic::QuasiStaticSolver> solver_;
  std::unique_ptr<Stepper> dynamics_;
  bool equilibrated_ = false;  // the live solver's committed state is an equilibrium
  QuasiStaticRunStats totals_;  // of the solvers and episodes already ended
  std::optional<CvodeRunStats> cvode_totals_;  // of CVODE episodes already ended
  DynamicEpisode episode_;      // the live one
  double episode_wall_start_ = 0.0;  // wall seconds of the run when it started (a steady clock)
  double ke_threshold_, unbalanced_threshold_, check_interval_;
  bool water_state_;   // liquid mode: the water is staggered with the mechanics
  double flow_step_;   // explicit.flow_time_step: the water's step, and the largest increment then
  bool water_cvode_;   // quasistatic.water = cvode
  double water_change_;       // quasistatic.water_change
  double water_increment_;    // the next water increment [s] (adaptive; checkpointed)
  const Scene& scene_;        // the cvode.* keys of the water's integrator
};

// The uniform mode's saturation rule where path segment k begins (no menisci while the segment's
// highest suction is at most s_sat; menisci at every solid contact otherwise): CVODE's and the
// quasi-static integrator's (the explicit contact law applies it at every step).
GranularModel::SaturationChanges saturation_rule_at_segment(GranularModel& model, const LoadingPath& path, int k);

// The stepper the scene's `integrator` key names. `kind`: "explicit" or "cvode" for a dynamic
// stepper whose explicit grid starts at `origin` (a quasi-static run's episodes).
std::unique_ptr<Stepper> make_stepper(GranularModel& model, const LoadingPath& path, const Scene& scene,
                                      const int& segment, double time_step, const ExplicitOptions& options,
                                      double critical_step);
std::unique_ptr<Stepper> make_dynamic_stepper(const std::string& kind, GranularModel& model, const LoadingPath& path,
                                              const Scene& scene, const int& segment, double time_step,
                                              const ExplicitOptions& options, double critical_step, double origin);

}  // namespace wetgrain::run
