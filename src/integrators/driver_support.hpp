#pragma once
// What the CVODE and IDA drivers share (internal to src/integrators): naming a state entry, the
// wall clock of a call, SUNDIALS' malloc'd flag names, and the failure report that carries an
// exception the System threw inside a SUNDIALS callback.
#include <chrono>
#include <cstdlib>
#include <exception>
#include <sstream>
#include <stdexcept>
#include <string>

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

}  // namespace wetgrain::driver
