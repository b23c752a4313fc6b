#pragma once
// What the steppers write into a checkpoint of their statistics (internal to src/run): a struct's
// counts as integers and back, and CVODE's run statistics under a key prefix (the CVODE stepper's
// own, "cvode", and the quasi-static stepper's of its ended episodes, "quasistatic.cvode").
#include <array>
#include <string>
#include <vector>

#include "wetgrain/io/checkpoint.hpp"
#include "wetgrain/run/run_stats.hpp"

namespace wetgrain::run {

template <typename Struct, std::size_t N>
std::vector<long long> count_ints(const Struct& s, const std::array<long Struct::*, N>& fields) {
  std::vector<long long> out;
  for (long Struct::*field : fields) out.push_back(s.*field);
  return out;
}

template <typename Struct, std::size_t N>
void set_counts(Struct& s, const std::array<long Struct::*, N>& fields, const std::vector<long long>& v,
                const std::string& key) {
  if (v.size() != N) throw io::CheckpointError("checkpoint: " + key + ": expected " + std::to_string(N) + " counts");
  for (std::size_t k = 0; k < N; ++k) s.*fields[k] = static_cast<long>(v[k]);
}

// The whole of a CvodeRunStats under `prefix`.totals, .wall_seconds, .carried_counts,
// .carried_worst, .carried_refreshes and .saturation_rule.
void put_cvode_run_stats(io::CheckpointData& d, const std::string& prefix, const CvodeRunStats& s);
CvodeRunStats read_cvode_run_stats(const io::CheckpointData& c, const std::string& prefix);

}  // namespace wetgrain::run
