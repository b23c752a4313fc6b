#include "wetgrain/system/state_layout.hpp"

#include <cstdio>
#include <stdexcept>

namespace wetgrain {

int StateLayout::add(const std::string& owner, const std::vector<std::string>& names,
                     const std::vector<std::string>& units, const std::vector<double>& tolerances) {
  if (names.size() != units.size() || names.size() != tolerances.size()) {
    throw std::invalid_argument("StateLayout::add: names, units and tolerances differ in length for " + owner);
  }
  Block b{owner, size_, names, units, tolerances};
  for (std::size_t k = 0; k < names.size(); ++k) block_of_.push_back(static_cast<int>(blocks_.size()));
  blocks_.push_back(std::move(b));
  size_ += static_cast<int>(names.size());
  return blocks_.back().offset;
}

StateLayout::Slices StateLayout::slices_since(int size_before, int entries) const {
  Slices s;
  s.offset_ = size_before;
  s.entries_ = entries;
  for (auto b = blocks_.rbegin(); b != blocks_.rend() && b->offset >= size_before; ++b) ++s.count_;
  for (int k = 0; k < s.count_; ++k) {
    const Block& b = blocks_[blocks_.size() - static_cast<std::size_t>(s.count_) + static_cast<std::size_t>(k)];
    if (static_cast<int>(b.names.size()) != entries || b.offset != s.index(k)) {
      throw std::logic_error("StateLayout::slices_since: block " + b.owner + " is not one of the component's slices");
    }
  }
  if (size_before + entries * s.count_ != size_) {
    throw std::logic_error("StateLayout::slices_since: the blocks since do not form one component");
  }
  return s;
}

std::string StateLayout::name(int entry) const {
  const Block& b = blocks_.at(block_of_.at(entry));
  const std::size_t k = static_cast<std::size_t>(entry - b.offset);
  return b.owner + ": " + b.names[k] + " [" + b.units[k] + "]";
}

double StateLayout::tolerance(int entry) const {
  const Block& b = blocks_.at(block_of_.at(entry));
  return b.tolerances[static_cast<std::size_t>(entry - b.offset)];
}

std::string StateLayout::describe() const {
  std::string out = "# index, entry, absolute tolerance\n";
  char line[256];
  for (int i = 0; i < size_; ++i) {
    std::snprintf(line, sizeof line, "%d, %s, %.3g\n", i, name(i).c_str(), tolerance(i));
    out += line;
  }
  return out;
}

}  // namespace wetgrain
