#pragma once
// What the CVODE and IDA drivers share (internal to src/integrators): naming a state entry, the
// wall clock of a call, SUNDIALS' malloc'd flag names, and the failure report that carries an
// exception the System threw inside a SUNDIALS callback.
#include <nvector/nvector_serial.h>
#include <sunmatrix/sunmatrix_sparse.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <exception>
#include <iostream>
#include <limits>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "klu_schur_solver.hpp"
#include "wetgrain/integrators/cvode_integrator.hpp"
#include "wetgrain/system/jacobian_check.hpp"
#include "wetgrain/system/system.hpp"

namespace wetgrain::driver {

// SUNDIALS' Get*ReturnFlagName return malloc'd strings: copied and freed here.
inline std::string owned_name(char* name, long flag) {
  std::string result = name ? std::string(name) : "flag " + std::to_string(flag);
  std::free(name);
  return result;
}

inline std::string entry_label(const System& system, int i) {
  std::ostringstream out;
  out << "[" << i << "] " << system.entry_name(i);
  return out.str();
}

class WallClock {
 public:
  explicit WallClock(double& total) : total_(total), start_(std::chrono::steady_clock::now()) {}
  ~WallClock() { total_ += std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count(); }
  WallClock(const WallClock&) = delete;
  WallClock& operator=(const WallClock&) = delete;

 private:
  double& total_;
  std::chrono::steady_clock::time_point start_;
};

// Throws std::runtime_error with `message`; when the System threw inside a callback (kept in
// `callback_error`, which is cleared), its message is appended and it is nested in the error.
[[noreturn]] inline void throw_failure(std::string message, std::exception_ptr& callback_error) {
  if (callback_error) {
    const std::exception_ptr inner = callback_error;
    callback_error = nullptr;
    try {
      std::rethrow_exception(inner);
    } catch (const std::exception& e) {
      message += "; the system threw: ";
      message += e.what();
      std::throw_with_nested(std::runtime_error(message));
    } catch (...) {
      message += "; the system threw a non-standard exception";
      std::throw_with_nested(std::runtime_error(message));
    }
  }
  throw std::runtime_error(message);
}

// The options both drivers take (`who`: "CvodeIntegrator" or "IdaIntegrator", for the message).
inline void validate_options(const CvodeOptions& o, double t0, const char* who) {
  const std::string name(who);
  if (!(o.rtol > 0.0) || !std::isfinite(o.rtol)) throw std::invalid_argument(name + ": rtol must be positive and finite");
  if (o.max_order < 1 || o.max_order > 5) throw std::invalid_argument(name + ": max_order must be within 1..5 (BDF)");
  if (o.max_events_at_same_time < 1 || o.max_steps_per_call < 1 || o.max_step < 0.0 || o.initial_step < 0.0) {
    throw std::invalid_argument(name + ": step and event limits must be positive");
  }
  if (!std::isfinite(t0)) throw std::invalid_argument(name + ": initial time must be finite");
}

// The System's absolute tolerances into `atol` (size entries), each checked: a zero tolerance on an
// entry that can be zero makes its error weight infinite.
inline void read_tolerances(const System& system, double* atol, int size, const char* who) {
  system.absolute_tolerances(atol);
  for (int i = 0; i < size; ++i) {
    if (!(atol[i] > 0.0) || !std::isfinite(atol[i])) {
      std::ostringstream msg;
      msg << who << ": absolute tolerance of " << entry_label(system, i) << " is " << atol[i]
          << " (must be positive and finite)";
      throw std::invalid_argument(msg.str());
    }
  }
}

inline void check_root_directions(const std::vector<int>& directions, const char* who) {
  for (const int d : directions) {
    if (d < -1 || d > 1) throw std::invalid_argument(std::string(who) + ": root directions must be -1, 0 or +1");
  }
}

// The Jacobian callbacks' first half: the pattern KLU analysed written into the matrix (SUNDIALS
// zeroes it, index arrays included, before every call). Throws if the System changed its pattern
// without saying so.
inline double* write_pattern(const SparsityPattern& pattern, const SparsityPattern& analysed, SUNMatrix jacobian) {
  if (!(pattern == analysed)) {
    throw std::runtime_error(
        "the Jacobian pattern changed without EventOutcome::pattern_changed (KLU would refactor with a stale analysis)");
  }
  const sunindextype nonzeros = pattern.nonzeros();
  if (SUNSparseMatrix_NNZ(jacobian) < nonzeros && SUNSparseMatrix_Reallocate(jacobian, nonzeros) != 0) {
    throw std::runtime_error("SUNSparseMatrix_Reallocate failed");
  }
  std::copy(pattern.row_start.begin(), pattern.row_start.end(), SUNSparseMatrix_IndexPointers(jacobian));
  std::copy(pattern.columns.begin(), pattern.columns.end(), SUNSparseMatrix_IndexValues(jacobian));
  return SUNSparseMatrix_Data(jacobian);
}

// SUNDIALS' error handler: a warning is counted and printed, an error kept for the failure report.
// Nothing may escape into SUNDIALS' C frames; the failing call still returns its flag.
inline void note_message(bool warning, const char* module, const char* function, const char* message,
                         const char* package, long& warnings, std::string& last_error) noexcept {
  try {
    const std::string where = std::string(module ? module : "?") + "/" + (function ? function : "?");
    if (warning) {
      ++warnings;
      std::cerr << package << " warning (" << where << "): " << (message ? message : "") << "\n";
    } else {
      last_error = where + ": " + (message ? message : "");
    }
  } catch (...) {
  }
}

// The counters a driver reports: its banked sessions, the live session, and KLU's own counts.
inline void total_stats(CvodeStats& out, const CvodeStats& banked, const CvodeStats& session, const KluCounters& klu) {
  out = banked;
  out += session;
  out.klu_analyses = klu.analyses;
  out.klu_factorisations = klu.factorisations;
  out.klu_full_factorisations = klu.full_factorisations;
}

// Roots exactly zero at a (re)start: which way each leaves zero, from an explicit Euler probe
// y + d rates of 0.1 of the smallest tolerance unit (rtol |y_i| + atol_i) along the motion, kept
// below 1e-6 of the interval to `target`. `moving` (optional) masks the entries that move (IDA:
// the differential ones). Returns found[k] = +1 / -1 for each zero root leaving in an accepted
// direction, empty when none does; counts its root evaluations in `root_evaluations`.
inline std::vector<int> probe_zero_roots(System& system, double t, double target, double rtol, int size,
                                         const double* values, const double* rates, const std::vector<char>* moving,
                                         const std::vector<double>& g, const std::vector<int>& directions,
                                         long& root_evaluations) {
  const int count = static_cast<int>(g.size());
  std::vector<double> atol(static_cast<std::size_t>(size)), probe(static_cast<std::size_t>(size)),
      g_probe(static_cast<std::size_t>(count));
  system.absolute_tolerances(atol.data());
  auto moves = [&](int i) { return moving == nullptr || (*moving)[static_cast<std::size_t>(i)] != 0; };
  double tolerance_time = std::numeric_limits<double>::infinity();
  for (int i = 0; i < size; ++i) {
    if (moves(i) && rates[i] != 0.0) {
      tolerance_time = std::min(tolerance_time, (rtol * std::abs(values[i]) + atol[i]) / std::abs(rates[i]));
    }
  }
  double probe_step = 0.1 * tolerance_time;
  if (target > t) probe_step = std::min(probe_step, 1e-6 * (target - t));
  if (!(probe_step > 0.0) || !std::isfinite(probe_step)) return {};  // at rest: nothing leaves zero
  for (int i = 0; i < size; ++i) probe[i] = values[i] + (moves(i) ? probe_step * rates[i] : 0.0);
  system.roots(t + probe_step, probe.data(), g_probe.data());
  ++root_evaluations;
  std::vector<int> found(static_cast<std::size_t>(count), 0);
  bool any = false;
  for (int k = 0; k < count; ++k) {
    if (g[k] != 0.0) continue;
    const int leaving = g_probe[k] > 0.0 ? 1 : (g_probe[k] < 0.0 ? -1 : 0);
    if (leaving != 0 && (directions[k] == 0 || directions[k] == leaving)) {
      found[k] = leaving;
      any = true;
    }
  }
  if (!any) found.clear();
  return found;
}

// Events closer than this are "at the same time": SUNDIALS locates roots only to 100 eps (|t| +
// |h|), and h is at most the span being integrated, [call_start, target].
inline double time_resolution(double t, double target, double call_start) {
  return 1000.0 * std::numeric_limits<double>::epsilon() *
         std::max({std::abs(t), std::abs(target - call_start), std::numeric_limits<double>::min()});
}

[[noreturn]] inline void throw_event_storm(const char* who, int events, double t, const int* found, int count,
                                           const char* advice) {
  std::ostringstream msg;
  msg.precision(15);
  msg << who << ": event storm: " << events << " events at t = " << t << " without time advancing (roots firing:";
  for (int k = 0; k < count; ++k) {
    if (found[k] != 0) msg << " " << k << (found[k] > 0 ? " rising" : " falling");
  }
  msg << ")." << advice;
  throw std::runtime_error(msg.str());
}

// The two drivers' Impl structs share the members these use by name (system, size, t, klu,
// matrix, klu_counters, analysed_pattern, registered_roots, banked, stop_requested, check_solver,
// reallocate, reinitialise): the logic below is the same for CVODE and IDA.

// The pattern changed at an event: KLU analyses it again. KLU refactors with its old symbolic
// analysis unless told; FULL also resizes the matrix. The re-initialisation that follows would
// force an analysis too (it re-initialises the linear solver), but only this call makes the
// dependence explicit and sizes the matrix to the new pattern.
template <class Driver>
void reanalyse_pattern(Driver& d, const char* who) {
  const SparsityPattern& pattern = d.system.pattern();
  const std::string defect = pattern_defect(pattern, d.size);
  if (!defect.empty()) {
    std::ostringstream msg;
    msg << who << ": invalid Jacobian pattern after the event at t = " << d.t << ": " << defect;
    throw std::runtime_error(msg.str());
  }
  d.check_solver(SUNLinSol_KLUReInit(d.klu, d.matrix, pattern.nonzeros(), SUNKLU_REINIT_FULL), "SUNLinSol_KLUReInit");
  d.klu_counters.schur.needs_analysis = true;
  d.analysed_pattern = pattern;
}

// The interrupt protocol (ImplicitIntegrator::set_interrupt). A callback refused on purpose and
// SUNDIALS returned with the last completed step, (reached, d.y): the driver stands there, tells
// the System, and forgets SUNDIALS' failure message. SUNDIALS cannot go on from a failure, so the
// next advance_to re-initialises there first (reinitialise_after_interrupt).
template <class Driver>
AdvanceResult interrupted_at(Driver& d, double reached, std::string& failure_message) {
  d.interrupt.happened = false;
  d.resume_after_interrupt = true;
  failure_message.clear();
  d.t = reached;
  d.system.observe(d.t, N_VGetArrayPointer(d.y));
  return AdvanceResult::interrupted;
}
template <class Driver>
void reinitialise_after_interrupt(Driver& d) {
  if (!d.resume_after_interrupt) return;
  d.resume_after_interrupt = false;
  d.klu_counters.keep_analysis = true;  // the same pattern: the LU's symbolic analysis still holds
  d.reinitialise(false);                // from the state in y, not the System's
}

// What the driver redoes after System::handle_events: reallocate on a layout change; otherwise
// re-analyse a changed pattern, and re-initialise unless only modes changed and the system asks to
// keep the history (EventOutcome::keep_history).
template <class Driver>
void act_on_outcome(Driver& d, const EventOutcome& outcome, const char* who) {
  if (outcome.layout_changed) {
    d.reallocate();
  } else {
    if (d.system.size() != d.size) {
      std::ostringstream msg;
      msg << who << ": the system's size changed from " << d.size << " to " << d.system.size()
          << " at the event at t = " << d.t << " without EventOutcome::layout_changed";
      throw std::runtime_error(msg.str());
    }
    const bool roots_changed = d.system.root_count() != d.registered_roots;
    if (outcome.pattern_changed) reanalyse_pattern(d, who);
    const bool carry_on = outcome.keep_history && !outcome.pattern_changed && !outcome.state_changed && !roots_changed;
    if (carry_on) {
      ++d.banked.switches_without_restart;
    } else if (outcome.pattern_changed || outcome.state_changed || outcome.modes_changed || roots_changed) {
      d.klu_counters.keep_analysis = !outcome.pattern_changed;
      d.reinitialise();
    }
  }
  if (outcome.stop) d.stop_requested = true;
}

}  // namespace wetgrain::driver
