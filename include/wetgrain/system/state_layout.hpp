#pragma once
// Hands out slices of the one state vector and names every entry with its unit and absolute
// tolerance: no other code does index arithmetic on the state. A component (the grains, the
// pairs, the pores' gas) lays out its blocks, one per member, and gets its Slices back: the typed
// accessor through which it addresses its entries.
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
  // One component's slices: `count` consecutive blocks of `entries` entries each (a grain's six, a
  // pair's two to four, a pore's two).
  class Slices {
   public:
    template <typename Member>
    int index(Member member, int entry = 0) const {
      return offset_ + entries_ * static_cast<int>(member) + entry;
    }
    // The member's slice of a state (or rate) vector.
    template <typename T, typename Member>
    T* of(T* y, Member member) const {
      return y + index(member);
    }
    int entries() const { return entries_; }
    int count() const { return count_; }

   private:
    friend class StateLayout;
    int offset_ = 0, entries_ = 0, count_ = 0;
  };
  // The blocks added since the layout had `size_before` entries, as one component's slices of
  // `entries` entries each; throws std::logic_error if one of them has another size.
  Slices slices_since(int size_before, int entries) const;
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
