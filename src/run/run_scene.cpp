// run_scene (run_scene.hpp): the inputs checked before anything is written, the model made from
// the sample (or a checkpoint), then the path walked segment by segment by a Stepper, with the
// outputs, the equilibrium test of holds, checkpoints and signals in between.
#include "wetgrain/run/run_scene.hpp"

#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <csignal>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <functional>
#include <iostream>
#include <memory>
#include <optional>
#include <sstream>

#include "run_outputs.hpp"
#include "wetgrain/integrators/explicit_scheme.hpp"
#include "wetgrain/io/atomic_file.hpp"
#include "wetgrain/io/bounded_read.hpp"
#include "wetgrain/io/checkpoint.hpp"
#include "wetgrain/io/csv_writer.hpp"
#include "wetgrain/io/run_directory.hpp"
#include "wetgrain/io/svg_force_chains.hpp"
#include "wetgrain/io/vtk_writer.hpp"
#include "wetgrain/model/core_porosity.hpp"
#include "wetgrain/model/sample.hpp"
#include "wetgrain/model/state_checks.hpp"
#include "wetgrain/physics/constants.hpp"
#include "wetgrain/run/stepper.hpp"
#include "wetgrain/system/mechanics_system.hpp"

namespace wetgrain::run {

namespace {

using Clock = std::chrono::steady_clock;

// SIGINT and SIGTERM ask the run to stop at the next step (the explicit scheme) or the next
// output row (CVODE, IDA, quasi-static; inside the row once it has taken more than
// stop_inside_interval_after_seconds): the handler only records the signal.
volatile std::sig_atomic_t stop_signal = 0;
extern "C" void on_stop_signal(int signal_number) { stop_signal = signal_number; }

// Thrown (not a std::exception, so nothing else catches it) where the run notices the signal.
struct Interrupted {
  int signal_number;
  std::string where;  // "t = ... s (step ..., segment k of K)"
};

const char* signal_name(int signal_number) {
  return signal_number == SIGINT ? "SIGINT" : signal_number == SIGTERM ? "SIGTERM" : "a signal";
}

// Floors and ceilings of a run (checked before it starts; docs/scene_keys.md, "Limits").
constexpr double min_time_step = 1e-15;      // [s], explicit.time_step, explicit.flow_time_step, cvode.max_step
constexpr double max_steps = 1e10;           // explicit steps (or CVODE steps forced by cvode.max_step)
constexpr double max_output_rows = 1e7;      // rows of timeseries.csv
constexpr double max_snapshots = 1e5;        // snapshots (5 files each)
constexpr double max_simulated_time = 1e3;   // [s] of path
// A run has diverged when its kinetic energy is above this many times what the start, the
// boundary and the menisci could have supplied (EnergyAudit): 2 leaves room for the energy error
// of a stable step (an elastic impact sits at 1), far below the 10^2.. 10^5 of stable runs' margin.
constexpr double energy_factor = 2.0;

// The checkpoint of the run in `dir` (checkpoint.wgc, or the previous one if the newest is
// missing), refused by name when it is not a checkpoint or another version wrote it.
io::CheckpointData read_checkpoint_of(const std::string& dir, const std::string& program) {
  if (dir.empty()) throw RunInputError("--resume '': an empty directory name; expected the directory of an interrupted run");
  std::string path = dir + "/checkpoint.wgc";
  struct stat st {};
  if (::stat(path.c_str(), &st) != 0 && ::stat((dir + "/checkpoint.previous.wgc").c_str(), &st) == 0) {
    path = dir + "/checkpoint.previous.wgc";
  }
  try {
    io::CheckpointData data =
        io::CheckpointData::parse(io::read_bounded_file(path, std::size_t{1} << 30, "checkpoint"), path);
    const std::string written_by = data.text("run.program");
    if (written_by != program) {
      throw RunInputError(path + ": run.program = '" + written_by + "': written by another version; expected a checkpoint of " + program);
    }
    return data;
  } catch (const io::InputFileError& e) {
    throw RunInputError(std::string(e.what()) + " (--resume " + dir + ")");
  } catch (const io::CheckpointError& e) {
    throw RunInputError(e.what());
  }
}

// Everything a run reads, checked before anything is written.
struct Inputs {
  std::optional<io::CheckpointData> checkpoint;
  std::string scene_path;
  std::vector<std::string> overrides;
  Scene scene;
  ContactParameters law;
  SampleFile sample;
  LoadingPath path;
  std::string mode_name;
  WaterMode mode = WaterMode::dry;
  bool water_state = false;
  std::string scene_hash;  // of a checkpoint: every key with the value used, and the sample's bytes
  std::string out_dir;
};

// --resume DIR: the scene, its overrides and the output directory are the checkpoint's.
void read_resume(const RunRequest& request, Inputs& in) {
  try {
    io::check_resumable_directory(request.resume_dir);  // before the checkpoint: a complete run has none
  } catch (const io::OutputDirectoryError& e) {
    throw RunInputError(e.what());
  }
  in.checkpoint = read_checkpoint_of(request.resume_dir, request.program);
  std::string joined;
  try {
    in.scene_path = in.checkpoint->text("run.scene");
    joined = in.checkpoint->text("run.overrides");
  } catch (const io::CheckpointError& e) {
    throw RunInputError(e.what());
  }
  if (io::find_control_character(in.scene_path) != std::string::npos || in.scene_path.empty() ||
      io::find_control_character(joined) != std::string::npos) {
    throw RunInputError(in.checkpoint->name() + ": run.scene or run.overrides holds a control character or is empty; "
                        "expected the scene path and --set values of the run");
  }
  std::size_t start = 0;
  while (start < joined.size()) {
    const std::size_t end = std::min(joined.find('\n', start), joined.size());
    in.overrides.push_back(joined.substr(start, end - start));
    start = end + 1;
  }
}

// CVODE applies the uniform mode's saturation rule (no menisci at s <= s_sat) at path breakpoints
// only (CvodeStepper::begin_segment): a ramp that crosses s_sat inside it would keep its menisci,
// or keep none, on the wrong side. The path must put a breakpoint at s_sat.
void check_saturation_breakpoints(const Inputs& in, double saturation_suction) {
  const LoadingPath& path = in.path;
  for (int k = 0; k < path.segment_count(); ++k) {
    const double s0 = path.at(path.start_time(k), k).suction, s1 = path.at(path.end_time(k), k).suction;
    if ((s0 - saturation_suction) * (s1 - saturation_suction) < 0.0) {
      throw RunInputError(in.scene_path + ": path segment " + std::to_string(k + 1) + " '" + path.text(k) +
                          "' takes the suction across water.saturation_suction = " + std::to_string(saturation_suction / 1e3) +
                          " kPa inside a ramp; with integrator = cvode and water.mode = uniform end the ramp at s_sat "
                          "(a breakpoint) and step on from there");
    }
  }
}

Inputs read_inputs(const RunRequest& request) {
  Inputs in;
  if (!request.resume_dir.empty()) {
    read_resume(request, in);
  } else {
    in.scene_path = request.scene_path;
    in.overrides = request.overrides;
  }
  try {
    in.scene = Scene::load(in.scene_path, in.overrides);
    in.law = resolve_law(in.scene);
    in.path = in.scene.loading_path(in.law.friction);
  } catch (const SceneError& e) {
    throw RunInputError(e.what());
  } catch (const LoadingPathError& e) {
    throw RunInputError(in.scene_path + ": " + e.what());
  }
  const Scene& scene = in.scene;
  in.mode_name = scene.text("water.mode");
  in.mode = water_mode_by_name(in.mode_name);
  in.water_state = in.mode == WaterMode::liquid || in.mode == WaterMode::full;
  const std::string integrator = scene.text("integrator");
  if (in.mode == WaterMode::uniform &&
      (integrator == "cvode" || integrator == "ida" ||
       (integrator == "quasistatic" && scene.text("quasistatic.dynamics") == "cvode"))) {
    check_saturation_breakpoints(in, scene.quantity("water.saturation_suction"));
  }
  try {
    in.sample = read_sample(scene.sample_path(), in.law.density);
  } catch (const std::runtime_error& e) {
    throw RunInputError(scene.origin("sample") + ": sample = '" + scene.text("sample") + "': " + e.what());
  }
  try {
    in.scene_hash = io::fnv1a_hex(scene.resolved_ini() + "\n--sample--\n" +
                                  io::read_bounded_file(scene.sample_path(), max_sample_bytes, "sample file"));
  } catch (const std::runtime_error& e) {
    throw RunInputError(scene.origin("sample") + ": " + e.what());
  }
  if (in.checkpoint && in.checkpoint->text("run.scene_hash") != in.scene_hash) {
    throw RunInputError(in.checkpoint->name() + ": written for another scene (scene hash " +
                        in.checkpoint->text("run.scene_hash") + ", now " + in.scene_hash + "): " + in.scene_path +
                        ", its --set values or its sample changed since; expected the checkpoint of this scene");
  }
  if (in.checkpoint) {
    in.out_dir = request.resume_dir;
  } else if (request.out_dir) {
    in.out_dir = *request.out_dir;
  } else {
    std::string base = in.scene_path.substr(in.scene_path.find_last_of('/') + 1);
    base = base.substr(0, base.find_last_of('.'));
    in.out_dir = "out/" + base;
  }
  return in;
}

// The model of the scene's sample at t = 0 (or, resumed, the checkpoint's whole state).
void make_model(const Inputs& in, GranularModel& model) {
  const Scene& scene = in.scene;
  model.particles = in.sample.particles;
  model.contacts = in.sample.contacts;
  model.settings.law = in.law;
  model.settings.water_mode = in.mode;
  model.settings.contact_angle = scene.quantity("water.contact_angle");
  model.settings.saturation_suction = scene.quantity("water.saturation_suction");
  model.thickness = scene.quantity_or("boundary.thickness", model.particles.mean_diameter());
  const Controls controls = in.path.at(0.0);
  model.apply_controls(controls);
  model.update_neighbours(true);
  // One evaluation with dt = 0 fills the contacts' forces for the boundary and the first row.
  model.update_boundary();
  model.evaluate_explicit_forces(0.0);
  model.update_boundary();
  model.events = ContactEvents{};  // the sample's own contacts are not events of this run
  if (in.water_state) {
    model.initialise_liquid(controls.suction);
    model.initialise_pores(controls.suction);  // pores, flooding; full mode: their gas
  }
  if (in.checkpoint) {
    // The whole state of the checkpoint replaces the one just made from the sample.
    try {
      io::restore_model(*in.checkpoint, model);
    } catch (const io::CheckpointError& e) {
      throw RunInputError(e.what());
    }
  }
}

// Floors and ceilings, checked before anything is written: a step or an interval so small that
// the run would never end (1e-20 s, a denormal 1e-310 s) is refused, not started.
void check_limits(const Inputs& in, double dt, double critical, bool explicit_run) {
  const Scene& scene = in.scene;
  const double duration = in.path.end_time();
  auto refuse = [](const std::string& origin, const char* format, double a, double b) {
    char text[320];
    std::snprintf(text, sizeof text, format, a, b);
    throw RunInputError(origin + text);
  };
  auto refuse_count = [&](const std::string& key, double value, double count, double ceiling, const char* what) {
    if (!(count <= ceiling)) {
      char text[320];
      std::snprintf(text, sizeof text, ": %s = %.6g s gives %.3g %s over the path's %.6g s; expected at most %.3g", key.c_str(),
                    value, count, what, duration, ceiling);
      throw RunInputError(scene.origin(key) + text);
    }
  };
  if (!(duration <= max_simulated_time)) {
    refuse(in.scene_path, ": path.segment: the path lasts %.6g s; expected at most %.6g s of simulated time", duration,
           max_simulated_time);
  }
  if (explicit_run) {
    if (!(dt >= min_time_step)) {
      refuse(scene.origin("explicit.time_step"), ": explicit.time_step = %.6g s; expected at least %.3g s", dt, min_time_step);
    }
    refuse_count("explicit.time_step", dt, duration / dt, max_steps, "steps");
  }
  if (const double h = scene.quantity("cvode.max_step"); h > 0.0) {
    if (!(h >= min_time_step)) {
      refuse(scene.origin("cvode.max_step"), ": cvode.max_step = %.6g s; expected 0 (unlimited) or at least %.3g s", h,
             min_time_step);
    }
    if (!explicit_run) refuse_count("cvode.max_step", h, duration / h, max_steps, "steps at least");
  }
  refuse_count("output.interval", scene.quantity("output.interval"), duration / scene.quantity("output.interval"),
               max_output_rows, "rows");
  if (scene.quantity("output.snapshot_interval") > 0.0) {
    refuse_count("output.snapshot_interval", scene.quantity("output.snapshot_interval"),
                 duration / scene.quantity("output.snapshot_interval"), max_snapshots, "snapshots");
  }
  if (explicit_run) {
    const double flow = scene.quantity("explicit.flow_time_step");
    if (!(flow >= min_time_step)) {
      refuse(scene.origin("explicit.flow_time_step"), ": explicit.flow_time_step = %.6g s; expected at least %.3g s", flow,
             min_time_step);
    }
  }
  if (explicit_run && dt > 10.0 * critical && !scene.boolean("explicit.allow_unstable")) {
    char text[300];
    std::snprintf(text, sizeof text, ": explicit.time_step = %.6g s is %.3g times the critical step %.3g s; expected at "
                  "most ten times it, or explicit.allow_unstable = true to run it anyway", dt, dt / critical, critical);
    throw RunInputError(scene.origin("explicit.time_step") + text);
  }
}

std::string describe_layout(const Inputs& in, GranularModel& model) {
  const LoadingPath& path = in.path;
  MechanicsSystem layout_only(model, [&path](double time) { return path.at(time); },
                              in.scene.quantity("cvode.atol_position"));
  if (in.scene.text("cvode.water_jacobian") == "volumes") layout_only.set_water_jacobian(MechanicsSystem::WaterJacobian::volumes);
  std::ostringstream out;
  out << "# state layout of " << in.scene_path << " (water mode " << in.mode_name << "): " << layout_only.size()
      << " entries, " << layout_only.pattern().nonzeros() << " Jacobian non-zeros, " << layout_only.root_count()
      << " root functions\n"
      << layout_only.layout().describe();
  return out.str();
}

const std::vector<std::string> timeseries_columns{
    "t", "p", "phi_mob", "s", "mu", "porosity", "l11", "l22", "coordination", "kinetic_energy",
    "negative_normal_fraction", "negative_drawn_fraction", "love_weber_p", "unbalanced_force", "menisci", "solid_contacts",
    "segment", "water_volume", "boundary_inflow", "water_balance_error", "mean_suction", "pore_water",
    "flooded_pores", "air_mass", "air_balance_error", "core_porosity", "suction_spread"};

void write_units(const std::string& out_dir) {
  io::write_units_csv(out_dir + "/units.csv",
                      {{"t", "s"}, {"p", "Pa"}, {"phi_mob", "rad"}, {"s", "Pa"}, {"mu", "1"},
                       {"porosity", "1"}, {"l11", "m"}, {"l22", "m"}, {"coordination", "1"},
                       {"kinetic_energy", "J"}, {"negative_normal_fraction", "1"},
                       {"negative_drawn_fraction", "1 (among contacts above output.force_threshold of the largest force)"},
                       {"love_weber_p", "Pa"},
                       {"unbalanced_force", "1 (largest unbalanced force / mean contact force)"},
                       {"menisci", "count"}, {"solid_contacts", "count"}, {"segment", "index (0-based)"},
                       {"water_volume", "m3 (menisci and grain films)"}, {"boundary_inflow", "m3 (cumulative)"},
                       {"water_balance_error", "1 ((water - initial - inflow) / initial)"},
                       {"mean_suction", "Pa (volume-weighted over the menisci)"},
                       {"pore_water", "m3 (flooded-pore water and pore vapour as liquid; part of water_volume)"},
                       {"flooded_pores", "count"}, {"air_mass", "kg (pore dry air and dissolved air; full mode)"},
                       {"air_balance_error", "1 ((air - initial - inflow) / initial; full mode)"},
                       {"core_porosity", "1 (void fraction within 0.6 R_s of the grains' median centre, model/core_porosity.hpp)"},
                       {"suction_spread", "1 (max |s_meniscus - s| / max(s, s_sat) over the unsubmerged menisci)"}});
}

// One run from its outputs' opening to its end: the loop over the path and what it writes.
class SceneRun {
 public:
  SceneRun(const RunRequest& request, Inputs& in, GranularModel& model, double dt, double critical,
           const ExplicitOptions& explicit_options, io::RunStatus& status);
  RunStats run();
  double time() const { return t_; }
  long steps() const { return stepper_->steps(); }
  int segment() const { return segment_; }

 private:
  void open_outputs();
  void restore_cursor(const io::CheckpointData& c);
  void check_state();
  void write_row(const SampleMeasures& s);
  void write_snapshot(const std::string& label);
  void write_checkpoint();
  [[noreturn]] void interrupt();
  void show_progress();
  bool hold_at_equilibrium(const SampleMeasures& s);
  void walk_segment();
  RunStats finish();

  const RunRequest& request_;
  Inputs& in_;
  const Scene& scene_;
  LoadingPath& path_;
  GranularModel& model_;
  io::RunStatus& status_;
  const double dt_, critical_;
  const ExplicitOptions explicit_options_;
  const std::string out_dir_;
  const double output_interval_, snapshot_interval_, threshold_, checkpoint_interval_;
  const double ke_threshold_, unbalanced_threshold_, creep_rate_, creep_window_, spread_limit_;
  std::unique_ptr<io::CsvWriter> timeseries_;
  std::unique_ptr<io::VtkSeriesWriter> vtk_;
  // The cursor of the walk (all of it in a checkpoint).
  double t_ = 0.0;
  int segment_ = 0;
  Controls controls_;
  double next_output_, next_snapshot_, next_checkpoint_;
  double last_row_time_ = -1.0;
  int snapshot_index_ = 0;
  long equilibrium_checks_ = 0;
  std::vector<long long> ended_holds_;  // segments whose hold ended early at equilibrium
  std::vector<double> ended_hold_times_;  // and when
  // The hold's porosity at its output rows, for the creep test of the equilibrium criterion.
  std::vector<std::pair<double, double>> hold_porosity_;
  std::unique_ptr<Stepper> stepper_;
  bool stopped_in_step_ = false;
  std::unique_ptr<EnergyAudit> audit_;
  const bool audit_trace_ = std::getenv("WETGRAIN_ENERGY_TRACE") != nullptr;
  Clock::time_point start_, last_progress_;
  double t_at_start_ = 0.0;  // the path time this process started from (a resumed run's checkpoint)
  // The holds this process finished: the share of each one's optional part (between its minimum
  // and its maximum) that it used, summed, for the ETA of the holds ahead.
  double hold_share_used_ = 0.0;
  int holds_finished_ = 0;
};

SceneRun::SceneRun(const RunRequest& request, Inputs& in, GranularModel& model, double dt, double critical,
                   const ExplicitOptions& explicit_options, io::RunStatus& status)
    : request_(request), in_(in), scene_(in.scene), path_(in.path), model_(model), status_(status), dt_(dt),
      critical_(critical), explicit_options_(explicit_options), out_dir_(in.out_dir),
      output_interval_(scene_.quantity("output.interval")), snapshot_interval_(scene_.quantity("output.snapshot_interval")),
      threshold_(scene_.quantity("output.force_threshold")),
      checkpoint_interval_(scene_.quantity("output.checkpoint_interval")),
      ke_threshold_(scene_.quantity("equilibrium.kinetic_energy")),
      unbalanced_threshold_(scene_.quantity("equilibrium.unbalanced_force")),
      creep_rate_(scene_.quantity("equilibrium.porosity_rate")), creep_window_(scene_.quantity("equilibrium.creep_window")),
      spread_limit_(scene_.quantity("equilibrium.suction_spread")),
      controls_(path_.at(0.0)), next_output_(output_interval_), next_snapshot_(snapshot_interval_),
      next_checkpoint_(checkpoint_interval_) {
  open_outputs();
  const std::optional<io::CheckpointData>& checkpoint = in.checkpoint;
  if (checkpoint) {
    // The segment and the holds that ended early, before anything reads the path (the implicit
    // system's controls do).
    try {
      segment_ = static_cast<int>(checkpoint->ints("run.counters", 3)[0]);
      const std::vector<long long> held = checkpoint->ints("run.ended_holds");
      const std::vector<double> held_until = checkpoint->doubles("run.ended_hold_times", static_cast<long>(held.size()));
      for (std::size_t k = 0; k < held.size(); ++k) path_.end_hold_at(static_cast<int>(held[k]), held_until[k]);
    } catch (const io::CheckpointError& e) {
      throw RunInputError(e.what());
    }
  }
  stepper_ = make_stepper(model_, path_, scene_, segment_, dt_, explicit_options_, critical_);
  if (checkpoint) {
    try {
      stepper_->restore(*checkpoint);
    } catch (const io::CheckpointError& e) {
      throw RunInputError(e.what());
    }
  } else {
    stepper_->begin_segment(0);  // a resumed run has it in its state
  }
  start_ = last_progress_ = Clock::now();
  // Divergence checks at every row, before it is written (a row with a NaN or a blown-up
  // energy is never a result): every number of the state finite, and the kinetic energy within
  // what the boundary and the menisci could have supplied (model/state_checks.hpp).
  audit_ = std::make_unique<EnergyAudit>(model_);
  if (checkpoint) {
    restore_cursor(*checkpoint);
  } else {
    write_row(model_.measure(threshold_));
    write_snapshot("start (point A)");
  }
  t_at_start_ = t_;
}

void SceneRun::open_outputs() {
  write_units(out_dir_);
  timeseries_ = std::make_unique<io::CsvWriter>(
      out_dir_ + "/timeseries.csv", timeseries_columns,
      std::vector<std::string>{"wetgrain run " + in_.scene_path, "SI units; see units.csv", "title: " + scene_.text("title")});
  vtk_ = std::make_unique<io::VtkSeriesWriter>(out_dir_, "snapshot");
  if (!in_.checkpoint) return;
  // The rows the interrupted run wrote up to its checkpoint, from its temporary, then ours.
  const io::CheckpointData& checkpoint = *in_.checkpoint;
  const std::string old_temporary = out_dir_ + "/" + checkpoint.text("run.timeseries_temporary");
  const long long bytes = checkpoint.integer("run.timeseries_bytes");
  std::string old;
  try {
    old = io::read_bounded_file(old_temporary, static_cast<std::size_t>(bytes) + (std::size_t{1} << 30), "time series");
  } catch (const io::InputFileError& e) {
    throw RunInputError(std::string(e.what()) + " (the interrupted run's rows up to its checkpoint)");
  }
  const std::string header = io::read_bounded_file(timeseries_->temporary_path(), std::size_t{1} << 20, "time series");
  if (static_cast<long long>(old.size()) < bytes || old.compare(0, header.size(), header) != 0) {
    throw RunInputError(old_temporary + ": shorter than the checkpoint's " + std::to_string(bytes) +
                        " bytes or with another header; expected the interrupted run's time series");
  }
  timeseries_->append_rows_text(old.substr(header.size(), static_cast<std::size_t>(bytes) - header.size()),
                                static_cast<std::size_t>(checkpoint.integer("run.timeseries_rows")));
  if (old_temporary != timeseries_->temporary_path()) (void)std::remove(old_temporary.c_str());
  std::vector<double> times = checkpoint.doubles("run.snapshot_times");
  vtk_->restore(times);
  io::remove_stale_temporaries(out_dir_);  // what a killed process was writing when it died
}

void SceneRun::restore_cursor(const io::CheckpointData& c) {
  try {
    const std::vector<double> times = c.doubles("run.times", 5);
    t_ = times[0];
    next_output_ = times[1];
    next_snapshot_ = times[2];
    next_checkpoint_ = times[3];
    last_row_time_ = times[4];
    const std::vector<long long> counters = c.ints("run.counters", 3);
    segment_ = static_cast<int>(counters[0]);
    snapshot_index_ = static_cast<int>(counters[1]);
    equilibrium_checks_ = counters[2];
    ended_holds_ = c.ints("run.ended_holds");
    ended_hold_times_ = c.doubles("run.ended_hold_times", static_cast<long>(ended_holds_.size()));
    const std::vector<double> rows = c.doubles("run.hold_porosity");
    if (rows.size() % 2 != 0) throw io::CheckpointError("run.hold_porosity: expected (time, porosity) pairs");
    hold_porosity_.clear();
    for (std::size_t k = 0; k + 1 < rows.size(); k += 2) hold_porosity_.emplace_back(rows[k], rows[k + 1]);
    const std::vector<double> ctl = c.doubles("run.controls", 4);
    controls_ = Controls{ctl[0], ctl[1], ctl[2], ctl[3]};
    EnergyAudit::Saved a;
    const std::vector<double> sums = c.doubles("audit.sums", 3);
    a.initial = sums[0];
    a.boundary_work = sums[1];
    a.capillary_work = sums[2];
    const std::vector<double> lp = c.doubles("audit.last_position"), lt = c.doubles("audit.last_traction");
    for (std::size_t k = 0; k + 1 < lp.size(); k += 2) a.last_position.push_back({lp[k], lp[k + 1]});
    for (std::size_t k = 0; k + 1 < lt.size(); k += 2) a.last_traction.push_back({lt[k], lt[k + 1]});
    a.keys = c.ints("audit.keys");
    a.gaps = c.doubles("audit.gaps", static_cast<long>(a.keys.size()));
    a.forces = c.doubles("audit.forces", static_cast<long>(a.keys.size()));
    audit_->restore(a);
  } catch (const io::CheckpointError& e) {
    throw RunInputError(e.what());
  }
}

void SceneRun::check_state() {
  auto where = [&]() {
    char text[200];
    std::snprintf(text, sizeof text, "run diverged at t = %.9g s (step %ld, segment %d): ", t_, steps(), segment_ + 1);
    return std::string(text);
  };
  const std::string non_finite = first_non_finite(model_);
  if (!non_finite.empty()) throw BlowUp(where() + non_finite);
  // Without inertia (integrator = ida) the velocities are algebraic, F / damping at every instant:
  // 1/2 m v^2 is not energy the grains store, and a force that changes at once (a flooding step)
  // makes it jump without any work done. The audit's premise does not hold there.
  if (stepper_->name() == "ida") return;
  EnergyAudit& audit = *audit_;
  audit.update(model_);
  if (audit_trace_) {
    std::fprintf(stderr, "energy t=%.6g K=%.6g available=%.6g ratio=%.3g W_b=%.3g W_cap=%.3g\n", t_, audit.kinetic(),
                 audit.available(), audit.kinetic() / audit.available(), audit.boundary_work(), audit.capillary_work());
  }
  if (!audit.exceeded(energy_factor)) return;
  const Particles& p = model_.particles;
  std::size_t worst = 0;
  double worst_energy = -1.0;
  for (std::size_t k = 0; k < p.size(); ++k) {
    const double e = 0.5 * p.mass[k] * norm2(p.velocity[k]) + 0.5 * p.inertia[k] * p.spin[k] * p.spin[k];
    if (e > worst_energy) worst_energy = e, worst = k;
  }
  char text[600];
  std::snprintf(text, sizeof text,
                "the kinetic energy %.3g J is more than twice the %.3g J the run could have supplied (start %.3g J, "
                "boundary work %.3g J, capillary work %.3g J, capillary potential %.3g J); grain %zu carries the most, "
                "%.3g J, at (%.6g, %.6g) m.%s",
                audit.kinetic(), audit.available(), audit.initial(), audit.boundary_work(), audit.capillary_work(),
                audit.capillary_potential(), worst, worst_energy, p.position[worst].x, p.position[worst].y,
                stepper_->name() == "explicit" ? " The step is probably above the stable one (see the critical step at the start)."
                                               : "");
  throw BlowUp(where() + text);
}

void SceneRun::write_row(const SampleMeasures& s) {
  if (t_ == last_row_time_) return;  // a segment's end can coincide with an output time
  last_row_time_ = t_;
  check_state();
  const GranularModel& m = model_;
  timeseries_->write_row({t_, controls_.p, controls_.phi_mob, controls_.suction, controls_.friction,
                          s.boundary.porosity, s.boundary.l11, s.boundary.l22, s.coordination,
                          s.kinetic_energy, s.negative_normal_fraction, s.negative_drawn_fraction, s.love_weber_p,
                          m.unbalanced_force_ratio(), static_cast<double>(s.menisci),
                          static_cast<double>(s.solid_contacts), static_cast<double>(segment_),
                          m.total_water(), m.boundary_inflow, m.water_balance_error(),
                          m.mean_suction(), m.pore_water(), static_cast<double>(m.flooded_pore_count()),
                          m.total_air(), m.air_balance_error(),
                          core_porosity(m.particles, overlapping_pairs(m.particles, m.contacts)),
                          m.suction_spread(controls_.suction)});
}

void SceneRun::write_snapshot(const std::string& label) {
  const Snapshot snap = make_snapshot(model_, t_, label, controls_);
  vtk_->add(snap);
  char name[64];
  std::snprintf(name, sizeof name, "/forces_%03d", snapshot_index_);
  io::ForceChainOptions all;
  all.title = label;
  io::write_force_chains_svg(out_dir_ + name + "_all.svg", snap, all);
  io::ForceChainOptions strong = all;
  strong.threshold_fraction = threshold_;
  io::write_force_chains_svg(out_dir_ + name + ".svg", snap, strong);
  io::ForceChainOptions negative = all;  // Figure 31, left: contacts the menisci pull together
  negative.negative_only = true;
  io::write_force_chains_svg(out_dir_ + name + "_negative.svg", snap, negative);
  // Pores (Figures 12 and 21): faces of the bond graph, free areas net of grains and menisci.
  std::snprintf(name, sizeof name, "/pores_%03d.csv", snapshot_index_);
  io::write_file_atomically(out_dir_ + name, pore_table(model_, label));
  // Menisci (Figure 15): the suction of each against its distance from the sample's centre.
  std::snprintf(name, sizeof name, "/menisci_%03d.csv", snapshot_index_);
  io::write_file_atomically(out_dir_ + name, menisci_table(model_, t_, label));
  ++snapshot_index_;
}

// The checkpoint: the whole state and the loop's cursor (io/checkpoint.hpp), written so that
// the previous one is kept until this one is complete.
void SceneRun::write_checkpoint() {
  stepper_->prepare_checkpoint(t_);
  io::CheckpointData d;
  d.put_text("run.program", request_.program);
  d.put_text("run.scene", in_.scene_path);
  std::string joined;
  for (const std::string& o : in_.overrides) joined += (joined.empty() ? "" : "\n") + o;
  d.put_text("run.overrides", joined);
  d.put_text("run.scene_hash", in_.scene_hash);
  d.put_double("run.critical", critical_);
  d.put_doubles("run.times", {t_, next_output_, next_snapshot_, next_checkpoint_, last_row_time_});
  d.put_ints("run.counters", {segment_, snapshot_index_, equilibrium_checks_});
  d.put_ints("run.ended_holds", ended_holds_);
  d.put_doubles("run.ended_hold_times", ended_hold_times_);
  std::vector<double> rows;
  for (const auto& [time, porosity] : hold_porosity_) rows.insert(rows.end(), {time, porosity});
  d.put_doubles("run.hold_porosity", rows);
  d.put_doubles("run.controls", {controls_.p, controls_.phi_mob, controls_.suction, controls_.friction});
  const std::string temporary = timeseries_->temporary_path();
  d.put_text("run.timeseries_temporary", temporary.substr(temporary.find_last_of('/') + 1));
  struct stat st {};
  if (::stat(temporary.c_str(), &st) != 0) throw std::runtime_error("checkpoint: cannot stat " + temporary);
  d.put_int("run.timeseries_bytes", static_cast<long long>(st.st_size));
  d.put_int("run.timeseries_rows", static_cast<long long>(timeseries_->rows_written()));
  d.put_doubles("run.snapshot_times", vtk_->times());
  const EnergyAudit::Saved a = audit_->save();
  d.put_doubles("audit.sums", {a.initial, a.boundary_work, a.capillary_work});
  std::vector<double> flat;
  for (const Vec2& x : a.last_position) flat.insert(flat.end(), {x.x, x.y});
  d.put_doubles("audit.last_position", flat);
  flat.clear();
  for (const Vec2& x : a.last_traction) flat.insert(flat.end(), {x.x, x.y});
  d.put_doubles("audit.last_traction", flat);
  d.put_ints("audit.keys", a.keys);
  d.put_doubles("audit.gaps", a.gaps);
  d.put_doubles("audit.forces", a.forces);
  stepper_->save(d);
  io::save_model(d, model_);
  {
    io::AtomicFile file(out_dir_ + "/checkpoint.wgc");
    file.write(d.serialise());
    const std::string current = out_dir_ + "/checkpoint.wgc", previous = out_dir_ + "/checkpoint.previous.wgc";
    struct stat existing {};
    if (::stat(current.c_str(), &existing) == 0) (void)std::rename(current.c_str(), previous.c_str());
    file.commit();
  }
  status_.checkpoint = "checkpoint.wgc";
  status_.simulated_time = t_;
  status_.steps = steps();
  status_.segment = segment_;
  io::write_run_status(out_dir_, status_);
  stepper_->after_checkpoint();
}

void SceneRun::interrupt() {
  char text[200];
  std::snprintf(text, sizeof text, "t = %.9g s (step %ld, segment %d of %d)", t_, steps(), segment_ + 1,
                path_.segment_count());
  status_.simulated_time = t_;
  status_.steps = steps();
  status_.segment = segment_;
  throw Interrupted{static_cast<int>(stop_signal), text};
}

void SceneRun::show_progress() {
  const auto now = Clock::now();
  if (request_.quiet || std::chrono::duration<double>(now - last_progress_).count() <= 1.0) return;
  last_progress_ = now;
  const double wall = std::chrono::duration<double>(now - start_).count();
  const double rate = static_cast<double>(steps()) / wall;
  // Wall seconds per second of path so far, times the path still to go. A hold ahead may end at
  // equilibrium anywhere between its minimum and its maximum, so the path to go lies between the
  // holds all ending at their minimum and all running to their maximum: the longest is a bound
  // (at today's cost per path second), the shortest not quite (equilibrium is checked at output
  // rows). Once holds have finished, the estimate takes the holds ahead to use the same share of
  // their optional part as the finished ones did on average; before that only the range is known.
  const double per_path_second = wall / std::max(t_ - t_at_start_, 1e-300);
  double shortest = 0.0, expected = 0.0;
  const double share = holds_finished_ > 0 ? hold_share_used_ / holds_finished_ : 1.0;
  for (int k = segment_; k < path_.segment_count(); ++k) {
    const double from = std::max(t_, path_.start_time(k));
    const double end = path_.end_time(k);
    if (!path_.is_hold(k) || path_.ended_early(k)) {
      shortest += std::max(0.0, end - from);
      expected += std::max(0.0, end - from);
      continue;
    }
    const double start = path_.start_time(k);
    const double min_end = std::min(end, start + path_.hold_min_duration(k));
    shortest += std::max(0.0, min_end - from);
    expected += std::max(0.0, min_end + share * (end - min_end) - from);
  }
  const double longest = path_.end_time() - t_;  // the holds ahead at their maximum
  char eta[128];
  if (longest - shortest <= 1e-9 * std::max(longest, 1e-300)) {
    std::snprintf(eta, sizeof eta, "ETA %.0f s", per_path_second * longest);
  } else if (holds_finished_ > 0) {
    std::snprintf(eta, sizeof eta, "ETA ~%.0f s (%.0f-%.0f s: holds end between their minimum and maximum)",
                  per_path_second * expected, per_path_second * shortest, per_path_second * longest);
  } else {
    std::snprintf(eta, sizeof eta, "ETA %.0f-%.0f s (holds end between their minimum and maximum)", per_path_second * shortest,
                  per_path_second * longest);
  }
  std::fprintf(stderr, "\rt = %.4g / %.4g s  segment %d/%d (%s)  %.0f steps/s  %s     ", t_, path_.end_time(),
               segment_ + 1, path_.segment_count(), path_.describe(segment_).c_str(), rate, eta);
}

// A hold ends early at equilibrium (after its minimum duration), checked at output rows.
bool SceneRun::hold_at_equilibrium(const SampleMeasures& s) {
  const double segment_end = path_.end_time(segment_);
  if (!(t_ - path_.start_time(segment_) >= path_.hold_min_duration(segment_) && t_ < segment_end - 0.5 * dt_)) return false;
  ++equilibrium_checks_;
  const std::optional<bool> own = stepper_->at_equilibrium();
  const bool at_rest = own ? *own
                           : s.kinetic_energy < ke_threshold_ && model_.unbalanced_force_ratio() < unbalanced_threshold_ &&
                                 creeping_slower_than(hold_porosity_, t_, creep_window_, creep_rate_);
  // With water as state, physical equilibrium also asks for the water's: the menisci's suction
  // uniform within equilibrium.suction_spread of the boundary's (when set).
  const bool water_settled = !(spread_limit_ > 0.0) || model_.suction_spread(controls_.suction) < spread_limit_;
  if (!at_rest || !water_settled) return false;
  path_.end_hold_at(segment_, t_);
  ended_holds_.push_back(segment_);
  ended_hold_times_.push_back(t_);
  return true;
}

// The current segment from t to its end (or to equilibrium, for a hold).
void SceneRun::walk_segment() {
  const bool hold = path_.is_hold(segment_);
  const std::function<bool()> stop_requested = [this]() { return stopped_in_step_ = stop_signal != 0; };
  while (t_ < path_.end_time(segment_) - 0.5 * dt_) {
    double target = std::min(next_output_, path_.end_time(segment_));
    if (snapshot_interval_ > 0.0) target = std::min(target, next_snapshot_);
    t_ = stepper_->advance_to(t_, target, segment_, controls_, stop_requested);
    if (stopped_in_step_) {
      write_checkpoint();
      interrupt();
    }
    if (t_ >= next_output_ - 0.5 * dt_) {
      // The row's measures also serve the equilibrium test (porosity and kinetic energy do not
      // depend on the force threshold).
      const SampleMeasures s = model_.measure(threshold_);
      write_row(s);
      next_output_ += output_interval_;
      if (hold) hold_porosity_.emplace_back(t_, s.boundary.porosity);
      const bool hold_ended = hold && hold_at_equilibrium(s);
      // Checkpoints, and stops by a signal that came while the stepper was not asking, happen here, at output rows.
      const bool checkpoint_due = checkpoint_interval_ > 0.0 && t_ >= next_checkpoint_ - 0.5 * dt_;
      if (checkpoint_due) {
        while (next_checkpoint_ < t_ + 0.5 * dt_) next_checkpoint_ += checkpoint_interval_;
        write_checkpoint();
      }
      if (stop_signal) {
        if (!checkpoint_due) write_checkpoint();
        interrupt();
      }
      if (hold_ended) break;
    }
    if (snapshot_interval_ > 0.0 && t_ >= next_snapshot_ - 0.5 * dt_) {
      write_snapshot("t = " + std::to_string(t_) + " s");
      next_snapshot_ += snapshot_interval_;
    }
    show_progress();
  }
}

RunStats SceneRun::run() {
  while (segment_ < path_.segment_count()) {
    walk_segment();
    controls_ = path_.at(t_, segment_);
    write_row(model_.measure(threshold_));
    char label[160];
    std::snprintf(label, sizeof label, "end of segment %d (p = %.4g kPa, phi_mob = %.3g deg, s = %.4g kPa)", segment_ + 1,
                  controls_.p / 1e3, controls_.phi_mob * 180.0 / constants::pi, controls_.suction / 1e3);
    write_snapshot(label);
    stepper_->end_segment(t_);
    hold_porosity_.clear();
    if (path_.is_hold(segment_)) {
      const double min = std::min(path_.hold_min_duration(segment_), path_.nominal_duration(segment_));
      const double optional = path_.nominal_duration(segment_) - min;
      if (optional > 0.0) {
        const double used = t_ - path_.start_time(segment_) - min;
        hold_share_used_ += std::clamp(used / optional, 0.0, 1.0);
        ++holds_finished_;
      }
    }
    ++segment_;
    stepper_->begin_segment(segment_);
  }
  if (!request_.quiet) std::fprintf(stderr, "\n");
  return finish();
}

RunStats SceneRun::finish() {
  timeseries_->finish();
  const GranularModel& m = model_;
  const SampleMeasures final_state = m.measure();
  RunStats stats;
  stats.integrator = stepper_->name();
  stats.scene = in_.scene_path;
  stats.wall_seconds = std::chrono::duration<double>(Clock::now() - start_).count();
  stepper_->report(stats);
  stats.time_step = dt_;
  stats.critical_time_step = critical_;
  stats.density_scaling = explicit_options_.density_scaling;
  stats.local_damping = explicit_options_.local_damping;
  stats.simulated_time = t_;
  stats.neighbour_list_builds = m.neighbours.builds();
  stats.equilibrium_checks = equilibrium_checks_;
  stats.events = m.events;
  stats.pore_rebuilds = m.pore_events.rebuilds;
  stats.floods = m.pore_events.floods;
  stats.drains = m.pore_events.drains;
  stats.submerged_menisci = m.pore_events.submerged;
  stats.grains = static_cast<long>(m.particles.size());
  stats.final_porosity = final_state.boundary.porosity;
  stats.snapshots = snapshot_index_;
  if (in_.water_state) {
    stats.water = BalanceStats{m.initial_water, m.total_water(), m.boundary_inflow, m.water_balance_error()};
  }
  if (in_.mode == WaterMode::full) {
    stats.air = BalanceStats{m.initial_air, m.total_air(), m.air_boundary_inflow, m.air_balance_error()};
  }
  io::write_file_atomically(out_dir_ + "/stats.json", stats.to_json());
  io::write_file_atomically(out_dir_ + "/scene.ini", scene_.resolved_ini());
  // The final state, as a sample file other scenes can start from.
  SampleFile final_sample;
  final_sample.header.push_back("final state of wetgrain run " + in_.scene_path + " at t = " + std::to_string(t_) + " s");
  final_sample.particles = m.particles;
  final_sample.contacts = m.contacts;
  io::write_file_atomically(out_dir_ + "/final.sample", format_sample(final_sample));
  // A complete run needs no checkpoint: it is not a result, and resuming it is refused anyway.
  (void)std::remove((out_dir_ + "/checkpoint.wgc").c_str());
  (void)std::remove((out_dir_ + "/checkpoint.previous.wgc").c_str());
  status_.checkpoint.clear();
  status_.status = "complete";
  status_.exit_code = 0;
  status_.simulated_time = t_;
  status_.steps = stats.steps;
  status_.segment = segment_;
  io::write_run_status(out_dir_, status_);
  return stats;
}

void announce(const Inputs& in, const GranularModel& model, bool explicit_run, double dt, double critical) {
  const char* name = in.scene_path.c_str();
  if (in.scene.text("integrator") == "quasistatic") {
    std::fprintf(stderr, "wetgrain run %s: %zu grains, %s grains, water %s, quasi-static (residual tolerance %.3g), "
                 "dynamic episodes by %s\n", name, model.particles.size(), in.law.name.c_str(), in.mode_name.c_str(),
                 in.scene.quantity("quasistatic.residual_tolerance"), in.scene.text("quasistatic.dynamics").c_str());
  } else if (explicit_run) {
    std::fprintf(stderr, "wetgrain run %s: %zu grains, %s grains, water %s, explicit dt = %.3g s, critical step %.3g s\n",
                 name, model.particles.size(), in.law.name.c_str(), in.mode_name.c_str(), dt, critical);
  } else {
    const bool ida = in.scene.text("integrator") == "ida";
    const bool by_state = MechanicsSystem::normal_branch_by_state(in.scene.text("cvode.normal_branch"),
                                                                  static_cast<int>(model.particles.size()), ida);
    const bool umfpack =
        CvodeStepper::umfpack_by_choice(in.scene.text("cvode.linear_solver"), static_cast<int>(model.particles.size()));
    std::fprintf(stderr, "wetgrain run %s: %zu grains, %s grains, water %s, %s rtol = %.3g, normal branch %s, %s\n", name,
                 model.particles.size(), in.law.name.c_str(), in.mode_name.c_str(), ida ? "IDA (inertia-free DAE)" : "CVODE",
                 in.scene.quantity("cvode.rtol"), by_state ? "by error control" : "by events", umfpack ? "UMFPACK" : "KLU");
  }
  if (explicit_run && dt > critical) {
    std::fprintf(stderr, "wetgrain run: warning: the step %.3g s is %.2f x the estimated critical step %.3g s "
                 "(a conservative bound: watch for divergence)\n", dt, dt / critical, critical);
  }
}

}  // namespace

ContactParameters resolve_law(const Scene& scene) {
  ContactParameters law = ContactParameters::by_name(scene.text("material"));
  auto pick = [&](const char* key, double& field) { field = scene.quantity_or(key, field); };
  pick("contact.friction", law.friction);
  pick("contact.normal_stiffness", law.normal_stiffness);
  pick("contact.unloading_stiffness", law.unloading_stiffness);
  pick("contact.tangential_stiffness", law.tangential_stiffness);
  pick("contact.normal_damping", law.normal_damping);
  pick("contact.tangential_damping", law.tangential_damping);
  pick("contact.global_damping", law.global_damping);
  // eta_Gtheta: a number, or the rule of contact.rotational_damping applied to the resolved eta_GL.
  law.global_rotational_damping = scene.text("contact.rotational_damping") == "printed"
                                      ? law.printed_rotational_damping
                                      : same_rate_rotational_damping(law.global_damping);
  pick("contact.global_rotational_damping", law.global_rotational_damping);
  law.density = scene.quantity("contact.density");
  if (law.unloading_stiffness < law.normal_stiffness) {
    throw SceneError(scene.origin("contact.unloading_stiffness") +
                     ": contact.unloading_stiffness must be at least contact.normal_stiffness (K_D >= K_N)");
  }
  return law;
}

RunResult run_scene(const RunRequest& request) {
  Inputs in = read_inputs(request);
  GranularModel model;
  make_model(in, model);
  ExplicitOptions explicit_options;
  explicit_options.density_scaling = in.scene.quantity("explicit.density_scaling");
  explicit_options.local_damping = in.scene.quantity("explicit.local_damping");
  // A resumed run quotes the critical step of the start, as the run it continues did.
  const double critical =
      in.checkpoint ? in.checkpoint->real("run.critical")
                    : critical_time_step(model.particles, model.contacts, in.law, 1, explicit_options.density_scaling);
  const double dt = in.scene.quantity_or("explicit.time_step", in.law.explicit_time_step);
  // The explicit scheme runs the whole path, or the dynamic episodes of a quasi-static run.
  const bool explicit_run = in.scene.text("integrator") == "explicit" ||
                            (in.scene.text("integrator") == "quasistatic" && in.scene.text("quasistatic.dynamics") == "explicit");
  check_limits(in, dt, critical, explicit_run);
  RunResult result;
  result.out_dir = in.out_dir;
  result.scene_path = in.scene_path;
  if (request.print_layout) {  // nothing is written
    result.status = RunResult::Status::layout_only;
    result.layout = describe_layout(in, model);
    return result;
  }
  try {
    if (in.checkpoint) {
      io::check_resumable_directory(in.out_dir);
    } else {
      io::prepare_output_directory(in.out_dir, request.overwrite);
    }
  } catch (const io::OutputDirectoryError& e) {
    throw RunInputError(e.what());
  }
  announce(in, model, explicit_run, dt, critical);
  io::RunStatus status;
  status.status = "running";
  status.program = request.program;
  status.scene = in.scene_path;
  status.command = request.command;
  status.pid = static_cast<long>(::getpid());
  status.started = io::utc_now();
  io::write_run_status(in.out_dir, status);
  if (request.catch_signals) {
    struct sigaction action {};
    action.sa_handler = on_stop_signal;
    sigemptyset(&action.sa_mask);
    action.sa_flags = 0;
    sigaction(SIGINT, &action, nullptr);
    sigaction(SIGTERM, &action, nullptr);
  }
  // From here on every way out sets run.json: complete (below), interrupted, or failed with the reason.
  try {
    SceneRun run(request, in, model, dt, critical, explicit_options, status);
    result.stats = run.run();
  } catch (const Interrupted& stop) {
    status.status = "interrupted";
    status.reason = std::string(signal_name(stop.signal_number)) + " at " + stop.where;
    status.exit_code = 128 + stop.signal_number;
    try {
      io::write_run_status(in.out_dir, status);
    } catch (...) {
    }
    if (!request.quiet) std::fprintf(stderr, "\n");
    std::fprintf(stderr, "wetgrain run: interrupted by %s at %s; no result yet, checkpoint %s/checkpoint.wgc: "
                 "wetgrain run --resume %s\n", signal_name(stop.signal_number), stop.where.c_str(), in.out_dir.c_str(),
                 in.out_dir.c_str());
    result.status = RunResult::Status::interrupted;
    result.exit_code = status.exit_code;
    return result;
  } catch (const std::exception& e) {
    status.status = "failed";
    status.reason = e.what();
    status.exit_code = dynamic_cast<const RunInputError*>(&e) ? 2 : 1;
    try {
      io::write_run_status(in.out_dir, status);
    } catch (...) {
    }
    throw;
  }
  return result;
}

}  // namespace wetgrain::run
