#pragma once
// run_scene: one experiment (a scene file) run to its end, its outputs written to a directory
// (timeseries.csv, units.csv, snapshots, stats.json, final.sample, run.json). The library function
// behind `wetgrain run`, `wetgrain bench`'s child runs and the tests.
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "wetgrain/io/scene_file.hpp"
#include "wetgrain/model/materials.hpp"
#include "wetgrain/run/run_stats.hpp"

namespace wetgrain::run {

// An input the run refuses before it starts (the scene, its sample, a checkpoint, the output
// directory): one line naming what is wrong and what was expected; the program's exit code 2.
class RunInputError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct RunRequest {
  std::string scene_path;              // with resume_dir empty
  std::vector<std::string> overrides;  // --set key=value
  std::optional<std::string> out_dir;  // none: out/<scene name> (an empty name is refused)
  bool overwrite = false;              // replace the earlier run in out_dir
  std::string resume_dir;              // continue the interrupted run there (scene and overrides are its own)
  bool print_layout = false;           // only describe the implicit system's state layout (RunResult::layout)
  bool quiet = false;                  // no progress line
  std::string program;                 // "wetgrain VERSION": written into run.json and checkpoints, checked on resume
  std::vector<std::string> command;    // the command line, for run.json
  // SIGINT and SIGTERM stop the run, with a checkpoint, at the next step (explicit), or at the next
  // output row (CVODE, IDA, quasi-static) unless the row is more than 5 s of work away, then inside
  // it: the handlers are installed once run.json says "running". False: signals are left alone.
  bool catch_signals = false;
};

struct RunResult {
  enum class Status { complete, interrupted, layout_only } status = Status::complete;
  int exit_code = 0;          // 0, or 128 + the signal that interrupted the run
  std::string out_dir;
  std::string scene_path;
  std::string layout;         // print_layout: the description
  RunStats stats;             // complete runs: what stats.json holds
};

// Runs the request. Throws RunInputError for a refused input (nothing written), BlowUp (the run
// diverged) or another std::exception for a failure during the run (run.json says "failed" with
// the reason). A signal ends it with Status::interrupted after a checkpoint.
RunResult run_scene(const RunRequest& request);

// The contact law of the scene: the material's Table III row, with any contact.* key the scene
// sets; SceneError where K_D < K_N.
ContactParameters resolve_law(const Scene& scene);

}  // namespace wetgrain::run
