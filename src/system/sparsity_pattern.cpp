#include <algorithm>

#include "wetgrain/system/system.hpp"

namespace wetgrain {

std::int64_t SparsityPattern::find(int row, int column) const {
  if (row < 0 || row >= size()) return -1;
  // Columns are sorted within each row (the pattern's invariant), so a binary search suffices:
  // rows hold a handful of entries in a DEM pattern but a meniscus or pore row can hold dozens.
  const auto begin = columns.begin() + row_start[row];
  const auto end = columns.begin() + row_start[row + 1];
  const auto it = std::lower_bound(begin, end, static_cast<std::int64_t>(column));
  if (it == end || *it != column) return -1;
  return static_cast<std::int64_t>(it - columns.begin());
}

}  // namespace wetgrain
