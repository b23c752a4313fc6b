#pragma once
// The steppers of a run: what advances the model along the loading path. The run driver
// (run_scene.hpp) owns the path, the outputs, the equilibrium test of holds and the checkpoints;
// a stepper owns its integrator and the statistics it adds. Two exist, the paper's explicit
// scheme and CVODE; a third (a quasi-static continuation, issue 14) implements the same calls:
// advance to a time under the path's controls, the path's breakpoints, statistics, checkpoint
// and restore hooks, and its own answer to "is this hold at equilibrium?".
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
#include "wetgrain/run/run_stats.hpp"

namespace wetgrain::run {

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
// the explicit flow scheme (films, then pores) every explicit.flow_time_step.
class ExplicitStepper : public Stepper {
 public:
  ExplicitStepper(GranularModel& model, const LoadingPath& path, double time_step, const ExplicitOptions& options,
                  long flow_every, double critical_step);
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
};

// CVODE on the model's MechanicsSystem: one integrator per path segment (it restarts at every
// breakpoint), and a new system after every checkpoint (a re-initialisation, so that a resumed
// run is the run that went on from the checkpoint).
class CvodeStepper : public Stepper {
 public:
  // `segment` is the driver's current segment (the system's controls read the path with it).
  CvodeStepper(GranularModel& model, const LoadingPath& path, const Scene& scene, const int& segment);
  ~CvodeStepper() override;
  std::string name() const override { return "cvode"; }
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
  std::unique_ptr<MechanicsSystem> system_;
  std::unique_ptr<CvodeIntegrator> cvode_;
  CvodeRunStats totals_;  // of the integrators and systems already replaced
};

// The stepper the scene's `integrator` key names.
std::unique_ptr<Stepper> make_stepper(GranularModel& model, const LoadingPath& path, const Scene& scene,
                                      const int& segment, double time_step, const ExplicitOptions& options,
                                      double critical_step);

}  // namespace wetgrain::run
