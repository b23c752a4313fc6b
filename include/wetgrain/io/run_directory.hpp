#pragma once
// The output directory of one run: which files a run writes (and so which an --overwrite may
// remove), the checks made before anything is written, and run.json, the run's status.
//
// A directory holds at most one run. run.json is written first ("running") and last
// ("complete", "interrupted" or "failed" with the reason); a directory whose run.json does not say
// "complete" holds no result, whatever other files it has.
#include <stdexcept>
#include <string>
#include <vector>

namespace wetgrain::io {

// An output directory that cannot be used; what() is one line naming it and what was expected.
class OutputDirectoryError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// `name` (a file name, no directory) is one a run writes: run.json, timeseries.csv, units.csv,
// stats.json, scene.ini, final.sample, snapshot.pvd, snapshot_{grains,contacts}_NNNNNN.vtp,
// forces_NNN[_all|_negative].svg, pores_NNN.csv, menisci_NNN.csv, checkpoint files, and any of
// them with an AtomicFile temporary suffix ".tmp-PID".
bool is_run_file(const std::string& name);
// The run files in `dir`, sorted; empty if it does not exist.
std::vector<std::string> run_files_in(const std::string& dir);

// Makes `dir` ready for a new run, before anything is written: refuses an empty name, a path that
// is not a directory, one that cannot be created or written, and one that holds an earlier run
// (any run file) unless `overwrite`, in which case those files, and nothing else, are removed.
// A directory whose run.json says another live process is running there is refused always.
void prepare_output_directory(const std::string& dir, bool overwrite);
// `dir` holds a run that may be resumed: its run.json says interrupted, or running with a process
// that is gone (a SIGKILL); not complete, failed, in progress or missing.
void check_resumable_directory(const std::string& dir);
// Removes the temporaries ("NAME.tmp-PID" of run files) that processes other than this one left
// in `dir` (a SIGKILL in the middle of a write). For a resumed run, once it has read what it needs.
void remove_stale_temporaries(const std::string& dir);

// The status record. Each write replaces run.json atomically.
struct RunStatus {
  std::string status;  // running, complete, interrupted, failed
  std::string reason;  // why it stopped (empty while running and when complete)
  std::string program; // "wetgrain 0.1.0"
  std::string scene;
  std::vector<std::string> command;
  long pid = 0;
  std::string started;  // UTC, ISO 8601
  double simulated_time = 0.0;
  long steps = 0;
  int segment = 0;
  std::string checkpoint;  // file name of the last complete checkpoint, if any
  int exit_code = -1;      // once it has stopped
};
void write_run_status(const std::string& dir, const RunStatus& status);
// The current UTC time as 2026-01-31T12:00:00Z.
std::string utc_now();
// JSON string escaping of any byte string (control characters as \u00XX).
std::string json_string(const std::string& text);

}  // namespace wetgrain::io
