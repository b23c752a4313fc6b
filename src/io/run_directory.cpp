#include "wetgrain/io/run_directory.hpp"

#include <dirent.h>
#include <fcntl.h>
#include <signal.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <ctime>
#include <fstream>
#include <regex>
#include <sstream>

#include "wetgrain/io/atomic_file.hpp"
#include "wetgrain/io/csv_writer.hpp"

namespace wetgrain::io {

namespace {

std::string strip_temporary_suffix(const std::string& name) {
  static const std::regex temporary(R"(^(.*)\.tmp-[0-9]+$)");
  std::smatch m;
  if (std::regex_match(name, m, temporary)) return m[1].str();
  return name;
}

// The pid of a run.json that says "running", or 0.
long running_pid(const std::string& dir) {
  std::ifstream in(dir + "/run.json");
  if (!in) return 0;
  std::stringstream text;
  text << in.rdbuf();
  const std::string s = text.str();
  if (s.find("\"status\": \"running\"") == std::string::npos) return 0;
  const std::size_t at = s.find("\"pid\": ");
  if (at == std::string::npos) return 0;
  return std::strtol(s.c_str() + at + 7, nullptr, 10);
}

}  // namespace

bool is_run_file(const std::string& given) {
  const std::string name = strip_temporary_suffix(given);
  static const char* const fixed[] = {"run.json",    "timeseries.csv", "units.csv",  "stats.json",
                                      "scene.ini",   "final.sample",   "snapshot.pvd", "checkpoint.wgc",
                                      "checkpoint.previous.wgc"};
  for (const char* f : fixed) {
    if (name == f) return true;
  }
  static const std::regex numbered(
      R"(^(forces_[0-9]{3,}(_all|_negative)?\.svg|pores_[0-9]{3,}\.csv|menisci_[0-9]{3,}\.csv|snapshot_(grains|contacts)_[0-9]{6,}\.vtp)$)");
  return std::regex_match(name, numbered);
}

std::vector<std::string> run_files_in(const std::string& dir) {
  std::vector<std::string> out;
  DIR* d = ::opendir(dir.c_str());
  if (!d) return out;
  while (const dirent* e = ::readdir(d)) {
    const std::string name = e->d_name;
    if (name == "." || name == "..") continue;
    if (is_run_file(name)) out.push_back(name);
  }
  ::closedir(d);
  std::sort(out.begin(), out.end());
  return out;
}

void prepare_output_directory(const std::string& dir, bool overwrite) {
  const std::string where = "--out '" + dir + "'";
  if (dir.empty()) throw OutputDirectoryError("--out '': an empty directory name; expected a directory to write the run into");
  struct stat st;
  if (::stat(dir.c_str(), &st) == 0 && !S_ISDIR(st.st_mode)) {
    throw OutputDirectoryError(where + ": exists and is not a directory; expected a directory (new or empty)");
  }
  try {
    make_directories(dir);
  } catch (const std::runtime_error& e) {
    throw OutputDirectoryError(where + ": " + e.what() + "; expected a directory that can be created");
  }
  // Writable for real (a read-only file system or mode bits; access() says yes to root regardless).
  const std::string probe = dir + "/.wetgrain-probe-" + std::to_string(static_cast<long>(::getpid()));
  const int fd = ::open(probe.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0600);
  if (fd < 0) {
    throw OutputDirectoryError(where + ": cannot write into it (" + std::string(std::strerror(errno)) +
                               "); expected a writable directory");
  }
  (void)::close(fd);
  (void)::unlink(probe.c_str());
  const std::vector<std::string> files = run_files_in(dir);
  if (files.empty()) return;
  const long pid = running_pid(dir);
  if (pid > 0 && pid != static_cast<long>(::getpid()) && ::kill(static_cast<pid_t>(pid), 0) == 0) {
    throw OutputDirectoryError(where + ": a run is in progress there (run.json: running, pid " + std::to_string(pid) +
                               "); expected a directory no live run is writing");
  }
  if (!overwrite) {
    std::string listed;
    for (std::size_t k = 0; k < files.size() && k < 3; ++k) listed += (k ? ", " : "") + files[k];
    if (files.size() > 3) listed += ", ...";
    throw OutputDirectoryError(where + ": holds an earlier run (" + std::to_string(files.size()) + " files: " + listed +
                               "); expected a new or empty directory, or --overwrite to replace that run");
  }
  for (const std::string& name : files) {
    const std::string path = dir + "/" + name;
    if (::unlink(path.c_str()) != 0 && errno != ENOENT) {
      throw OutputDirectoryError(where + ": --overwrite cannot remove '" + name + "' (" + std::strerror(errno) +
                                 "); expected the earlier run's files to be removable");
    }
  }
}

void check_resumable_directory(const std::string& dir) {
  const std::string where = "--resume '" + dir + "'";
  std::ifstream in(dir + "/run.json");
  if (!in) throw OutputDirectoryError(where + ": no run.json; expected the directory of an interrupted run");
  std::stringstream text;
  text << in.rdbuf();
  const std::string s = text.str();
  auto says = [&s](const char* status) { return s.find(std::string("\"status\": \"") + status + "\"") != std::string::npos; };
  if (says("interrupted")) return;
  if (says("running")) {
    const long pid = running_pid(dir);
    if (pid > 0 && pid != static_cast<long>(::getpid()) && ::kill(static_cast<pid_t>(pid), 0) == 0) {
      throw OutputDirectoryError(where + ": a run is in progress there (pid " + std::to_string(pid) +
                                 "); expected an interrupted run");
    }
    return;  // killed: resumed from its last checkpoint
  }
  const char* found = says("complete") ? "complete" : says("failed") ? "failed" : "of unknown status";
  throw OutputDirectoryError(where + ": run.json says the run is " + std::string(found) +
                             "; expected an interrupted run (only those are resumed)");
}

void remove_stale_temporaries(const std::string& dir) {
  static const std::regex temporary(R"(^.*\.tmp-([0-9]+)$)");
  const std::string ours = std::to_string(static_cast<long>(::getpid()));
  for (const std::string& name : run_files_in(dir)) {
    std::smatch m;
    if (std::regex_match(name, m, temporary) && m[1].str() != ours) (void)::unlink((dir + "/" + name).c_str());
  }
}

std::string json_string(const std::string& text) {
  std::string out = "\"";
  for (unsigned char ch : text) {
    if (ch == '"' || ch == '\\') {
      out += '\\';
      out += static_cast<char>(ch);
    } else if (ch == '\n') {
      out += "\\n";
    } else if (ch < 0x20 || ch == 0x7f) {
      char code[8];
      std::snprintf(code, sizeof code, "\\u%04x", ch);
      out += code;
    } else {
      out += static_cast<char>(ch);
    }
  }
  return out + "\"";
}

std::string utc_now() {
  const std::time_t now = std::time(nullptr);
  std::tm tm{};
  gmtime_r(&now, &tm);
  char text[32];
  std::strftime(text, sizeof text, "%Y-%m-%dT%H:%M:%SZ", &tm);
  return text;
}

void write_run_status(const std::string& dir, const RunStatus& s) {
  std::string command;
  for (const std::string& word : s.command) command += (command.empty() ? "" : ", ") + json_string(word);
  std::ostringstream out;
  out << "{\n  \"status\": " << json_string(s.status) << ",\n  \"reason\": " << json_string(s.reason)
      << ",\n  \"program\": " << json_string(s.program) << ",\n  \"scene\": " << json_string(s.scene)
      << ",\n  \"command\": [" << command << "],\n  \"pid\": " << s.pid << ",\n  \"started\": " << json_string(s.started)
      << ",\n  \"updated\": " << json_string(utc_now()) << ",\n  \"simulated_time\": " << format_round_trip(s.simulated_time)
      << ",\n  \"steps\": " << s.steps << ",\n  \"segment\": " << s.segment
      << ",\n  \"checkpoint\": " << json_string(s.checkpoint);
  if (s.exit_code >= 0) out << ",\n  \"exit_code\": " << s.exit_code;
  out << "\n}\n";
  write_file_atomically(dir + "/run.json", out.str());
}

}  // namespace wetgrain::io
