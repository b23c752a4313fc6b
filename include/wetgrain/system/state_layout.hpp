#pragma once
// Hands out slices of the one state vector and names every entry with its unit and absolute
// tolerance (ARCHITECTURE.md principle 1): no other code does index arithmetic on the state.
#include <string>
#include <vector>

namespace wetgrain {

class StateLayout {
 public:
  struct Block {
    std::string owner;                 // "grain 12", "contact 3-17"
    int offset = 0;
    std::vector<std::string> names;    // "x", "vx", ...
    std::vector<std::string> units;    // "m", "m/s", ...
    std::vector<double> tolerances;    // absolute tolerance of each entry
  };
  // Appends a block and returns its offset.
  int add(const std::string& owner, const std::vector<std::string>& names,
          const std::vector<std::string>& units, const std::vector<double>& tolerances);
  int size() const { return size_; }
  const std::vector<Block>& blocks() const { return blocks_; }
  std::string name(int entry) const;     // "grain 12: x [m]"
  double tolerance(int entry) const;
  // One line per entry: index, name, unit, tolerance (for `wetgrain run --print-layout`).
  std::string describe() const;

 private:
  std::vector<Block> blocks_;
  std::vector<int> block_of_;  // entry -> block
  int size_ = 0;
};

}  // namespace wetgrain
