#pragma once
// Checkpoints of a run (`wetgrain run`, output.checkpoint_interval, SIGINT/SIGTERM; resumed with
// `wetgrain run --resume DIR`). A versioned text file of named records, one a line:
//   wetgrain-checkpoint 1
//   <key> d <n> <16 hex digits per double: its bit pattern, exact>
//   <key> i <n> <decimal integers>
//   <key> t <hex bytes of a text>
// The records are the whole state a step reads (save_model) and the run loop's cursor (the
// runner's own keys). Reading checks every record it asks for and names the file and key.
#include <cstdint>
#include <map>
#include <stdexcept>
#include <string>
#include <vector>

#include "wetgrain/model/granular_model.hpp"

namespace wetgrain::io {

class CheckpointError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

constexpr int checkpoint_format = 2;  // 2: session 5 (run.counters of 3, the CVODE and saturation counts under cvode.*)

class CheckpointData {
 public:
  void put_text(const std::string& key, const std::string& value);
  void put_doubles(const std::string& key, const std::vector<double>& values);
  void put_ints(const std::string& key, const std::vector<long long>& values);
  void put_double(const std::string& key, double value) { put_doubles(key, {value}); }
  void put_int(const std::string& key, long long value) { put_ints(key, {value}); }
  std::string serialise() const;

  // Throws CheckpointError "NAME: ..." on a malformed file.
  static CheckpointData parse(const std::string& text, const std::string& name);
  std::string text(const std::string& key) const;
  std::vector<double> doubles(const std::string& key, long expected_size = -1) const;
  std::vector<long long> ints(const std::string& key, long expected_size = -1) const;
  double real(const std::string& key) const { return doubles(key, 1)[0]; }
  long long integer(const std::string& key) const { return ints(key, 1)[0]; }
  bool has(const std::string& key) const { return index_.count(key) > 0; }
  const std::string& name() const { return name_; }

 private:
  struct Record {
    std::string key;
    char kind;
    std::vector<std::string> fields;
  };
  const Record& record(const std::string& key, char kind) const;
  std::string name_;
  std::vector<Record> records_;
  std::map<std::string, std::size_t> index_;
};

// Every member of the model a step reads or an output reports (configuration the scene gives,
// such as the contact law, is not saved: the resumed run sets it from the same scene).
void save_model(CheckpointData& data, const GranularModel& model);
void restore_model(const CheckpointData& data, GranularModel& model);

// FNV-1a, 64 bits, as 16 hex digits: the scene hash of a checkpoint.
std::string fnv1a_hex(const std::string& text);

}  // namespace wetgrain::io
