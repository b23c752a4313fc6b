#include "wetgrain/system/jacobian_check.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>
#include <stdexcept>

namespace wetgrain {

namespace {

constexpr double machine_epsilon = std::numeric_limits<double>::epsilon();

std::string entry_label(const System& system, int i) {
  std::ostringstream out;
  out << "[" << i << "] " << system.entry_name(i);
  return out.str();
}

void evaluate_rhs(System& system, double t, const std::vector<double>& y, std::vector<double>& ydot,
                  int column) {
  const int status = system.rhs(t, y.data(), ydot.data());
  if (status != 0) {
    std::ostringstream msg;
    msg << "finite-difference Jacobian: rhs returned " << status << " at t = " << t
        << " with entry " << entry_label(system, column) << " perturbed to " << y[column];
    throw std::runtime_error(msg.str());
  }
}

}  // namespace

std::string pattern_defect(const SparsityPattern& pattern, int n) {
  std::ostringstream msg;
  if (n < 0 || pattern.row_start.size() != static_cast<std::size_t>(n) + 1) {
    msg << "row_start has " << pattern.row_start.size() << " entries for " << n << " rows (needs n + 1)";
    return msg.str();
  }
  if (pattern.row_start.front() != 0 || pattern.row_start.back() != pattern.nonzeros()) {
    msg << "row_start runs from " << pattern.row_start.front() << " to " << pattern.row_start.back()
        << " but there are " << pattern.nonzeros() << " column entries";
    return msg.str();
  }
  for (int i = 0; i < n; ++i) {
    const std::int64_t begin = pattern.row_start[i], end = pattern.row_start[i + 1];
    if (end < begin) {
      msg << "row " << i << " ends (" << end << ") before it starts (" << begin << ")";
      return msg.str();
    }
    bool has_diagonal = false;
    for (std::int64_t p = begin; p < end; ++p) {
      const std::int64_t c = pattern.columns[p];
      if (c < 0 || c >= n) {
        msg << "row " << i << " has column " << c << " outside [0, " << n << ")";
        return msg.str();
      }
      if (p > begin && c <= pattern.columns[p - 1]) {
        msg << "row " << i << " has columns out of order or repeated (" << pattern.columns[p - 1]
            << " then " << c << ")";
        return msg.str();
      }
      has_diagonal = has_diagonal || c == i;
    }
    if (!has_diagonal) {
      // docs/theory/integration.md, "SUNDIALS 6.4.1 and KLU: what the driver relies on", item 4: SUNDIALS 6.4.1 adds the identity in O(M N) when a diagonal is missing.
      msg << "row " << i << " does not store its diagonal entry (store it even where it is zero)";
      return msg.str();
    }
  }
  return {};
}

FiniteDifferenceJacobian finite_difference_jacobian(System& system, double t,
                                                    const std::vector<double>& y,
                                                    const FiniteDifferenceOptions& options) {
  const int n = system.size();
  if (static_cast<int>(y.size()) != n) {
    std::ostringstream msg;
    msg << "finite-difference Jacobian: y has " << y.size() << " entries, the system " << n;
    throw std::runtime_error(msg.str());
  }
  if (!options.typical_scale.empty() && static_cast<int>(options.typical_scale.size()) != n) {
    throw std::runtime_error("finite-difference Jacobian: typical_scale must be empty or have size() entries");
  }
  FiniteDifferenceJacobian fd;
  fd.pattern = system.pattern();
  const std::string defect = pattern_defect(fd.pattern, n);
  if (!defect.empty()) throw std::runtime_error("finite-difference Jacobian: invalid pattern: " + defect);
  const auto nnz = static_cast<std::size_t>(fd.pattern.nonzeros());
  fd.values.assign(nnz, 0.0);
  fd.error_estimate.assign(nnz, 0.0);
  fd.typical_scale.assign(n, 0.0);
  fd.steps.assign(n, 0.0);
  fd.row_scale.assign(n, 0.0);

  std::vector<double> atol(n);
  system.absolute_tolerances(atol.data());

  // Column view of the pattern: for column j, the rows that hold it and their positions, so that
  // each finite-difference column is matched against the pattern in O(n) rather than O(n log).
  std::vector<std::int64_t> column_start(n + 1, 0), column_rows(nnz), column_positions(nnz);
  for (std::size_t p = 0; p < nnz; ++p) ++column_start[fd.pattern.columns[p] + 1];
  for (int j = 0; j < n; ++j) column_start[j + 1] += column_start[j];
  {
    std::vector<std::int64_t> fill(column_start.begin(), column_start.end() - 1);
    for (int i = 0; i < n; ++i) {
      for (std::int64_t p = fd.pattern.row_start[i]; p < fd.pattern.row_start[i + 1]; ++p) {
        const std::int64_t slot = fill[fd.pattern.columns[p]]++;
        column_rows[slot] = i;
        column_positions[slot] = p;
      }
    }
  }

  std::vector<double> work = y, plus(n), minus(n), half_plus(n), half_minus(n);
  std::vector<std::int64_t> position_in_column(n, -1);
  std::vector<OutsidePatternEntry> candidates;
  for (int j = 0; j < n; ++j) {
    const double scale = options.typical_scale.empty()
                             ? std::max(std::abs(y[j]), atol[j] / options.reference_rtol)
                             : options.typical_scale[j];
    if (!(scale > 0.0) || !std::isfinite(scale)) {
      std::ostringstream msg;
      msg << "finite-difference Jacobian: entry " << entry_label(system, j) << " has typical scale "
          << scale << " (value " << y[j] << ", atol " << atol[j] << ")";
      throw std::runtime_error(msg.str());
    }
    fd.typical_scale[j] = scale;
    const double h = options.relative_step * scale;
    // Divide by the perturbations that were actually applied (y_j + h rounds), not by h.
    const double up = y[j] + h, down = y[j] - h, half_up = y[j] + 0.5 * h, half_down = y[j] - 0.5 * h;
    const double width = up - down, half_width = half_up - half_down;
    fd.steps[j] = 0.5 * width;
    work[j] = up;
    evaluate_rhs(system, t, work, plus, j);
    work[j] = down;
    evaluate_rhs(system, t, work, minus, j);
    work[j] = half_up;
    evaluate_rhs(system, t, work, half_plus, j);
    work[j] = half_down;
    evaluate_rhs(system, t, work, half_minus, j);
    work[j] = y[j];
    fd.rhs_evaluations += 4;

    for (std::int64_t s = column_start[j]; s < column_start[j + 1]; ++s) {
      position_in_column[column_rows[s]] = column_positions[s];
    }
    for (int i = 0; i < n; ++i) {
      const double derivative = (plus[i] - minus[i]) / width;
      const double half_derivative = (half_plus[i] - half_minus[i]) / half_width;
      if (!std::isfinite(derivative) || !std::isfinite(half_derivative)) {
        std::ostringstream msg;
        msg << "finite-difference Jacobian: d(rate of " << entry_label(system, i) << ")/d("
            << entry_label(system, j) << ") is not finite at t = " << t;
        throw std::runtime_error(msg.str());
      }
      // D(h) - D(h/2) = (3/4) c h^2 for truncation c h^2, so 4/3 of it is D(h)'s truncation error.
      // Rounding: each evaluation errs by >= eps |f|, i.e. D(h/2) by ~2 eps |f| / h; twice that.
      const double largest_rate = std::max({std::abs(plus[i]), std::abs(minus[i]),
                                            std::abs(half_plus[i]), std::abs(half_minus[i])});
      const double error = (4.0 / 3.0) * std::abs(derivative - half_derivative) +
                           8.0 * machine_epsilon * largest_rate / width;
      fd.row_scale[i] = std::max(fd.row_scale[i], std::abs(derivative) * scale);
      const std::int64_t p = position_in_column[i];
      if (p >= 0) {
        fd.values[p] = derivative;
        fd.error_estimate[p] = error;
      } else if (std::abs(derivative) > 4.0 * error) {
        candidates.push_back({i, j, derivative, error});
      }
    }
    for (std::int64_t s = column_start[j]; s < column_start[j + 1]; ++s) {
      position_in_column[column_rows[s]] = -1;
    }
  }

  // Significance needs the whole row's scale, known only once every column is done.
  auto relative_size = [&fd](const OutsidePatternEntry& e) {
    return std::abs(e.value) * fd.typical_scale[e.column] / fd.row_scale[e.row];
  };
  for (const OutsidePatternEntry& e : candidates) {
    if (fd.row_scale[e.row] > 0.0 && relative_size(e) > options.outside_pattern_threshold) {
      fd.outside_pattern.push_back(e);
    }
  }
  std::sort(fd.outside_pattern.begin(), fd.outside_pattern.end(),
            [&](const OutsidePatternEntry& a, const OutsidePatternEntry& b) {
              return relative_size(a) > relative_size(b);
            });
  return fd;
}

JacobianComparison compare_jacobian(System& system, double t, const std::vector<double>& y,
                                    const JacobianCheckOptions& options) {
  JacobianComparison result;
  result.finite_difference = finite_difference_jacobian(system, t, y, options.finite_difference);
  const FiniteDifferenceJacobian& fd = result.finite_difference;
  const SparsityPattern& pattern = fd.pattern;
  std::vector<double> analytic(static_cast<std::size_t>(pattern.nonzeros()), 0.0);
  const int status = system.jacobian(t, y.data(), analytic.data());
  if (status != 0) {
    std::ostringstream msg;
    msg << "compare_jacobian: jacobian returned " << status << " at t = " << t;
    throw std::runtime_error(msg.str());
  }
  if (!(system.pattern() == pattern)) {
    throw std::runtime_error("compare_jacobian: the pattern changed while the Jacobian was evaluated");
  }

  std::vector<JacobianEntryComparison> errors;
  for (int i = 0; i < pattern.size(); ++i) {
    for (std::int64_t p = pattern.row_start[i]; p < pattern.row_start[i + 1]; ++p) {
      const int j = static_cast<int>(pattern.columns[p]);
      JacobianEntryComparison e;
      e.row = i;
      e.column = j;
      e.analytic = analytic[p];
      e.finite_difference = fd.values[p];
      e.error_estimate = fd.error_estimate[p];
      if (!std::isfinite(e.analytic)) {
        e.relative_error = std::numeric_limits<double>::infinity();
      } else {
        const double row_in_column_units = fd.row_scale[i] / fd.typical_scale[j];
        const double unexplained =
            std::max(0.0, std::abs(e.analytic - e.finite_difference) - e.error_estimate);
        const double scale = std::abs(e.analytic) + options.negligible_relative_to_row * row_in_column_units;
        e.relative_error = unexplained == 0.0 ? 0.0
                           : scale > 0.0      ? unexplained / scale
                                              : std::numeric_limits<double>::infinity();
        const double twin_scale = std::abs(e.finite_difference) + row_in_column_units;
        const double twin_error = e.error_estimate == 0.0 ? 0.0
                                  : twin_scale > 0.0      ? e.error_estimate / twin_scale
                                                          : std::numeric_limits<double>::infinity();
        result.max_finite_difference_relative_error =
            std::max(result.max_finite_difference_relative_error, twin_error);
      }
      if (result.worst.row < 0 || e.relative_error > result.max_relative_error) {
        result.max_relative_error = e.relative_error;
        result.worst = e;
      }
      if (e.relative_error > 0.0) errors.push_back(e);
    }
  }
  const auto listed = std::min(errors.size(), static_cast<std::size_t>(std::max(options.entries_listed, 0)));
  std::partial_sort(errors.begin(), errors.begin() + static_cast<std::ptrdiff_t>(listed), errors.end(),
                    [](const JacobianEntryComparison& a, const JacobianEntryComparison& b) {
                      return a.relative_error > b.relative_error;
                    });
  errors.resize(listed);
  result.largest_errors = std::move(errors);
  result.outside_pattern = fd.outside_pattern;
  return result;
}

std::string JacobianComparison::report(const System& system) const {
  std::ostringstream out;
  out.precision(6);
  out << "Jacobian check over " << finite_difference.pattern.nonzeros()
      << " pattern entries: largest relative error " << max_relative_error
      << " (beyond the finite difference's own error); finite-difference twin good to "
      << max_finite_difference_relative_error << " relative\n";
  for (const JacobianEntryComparison& e : largest_errors) {
    out << "  d(rate of " << entry_label(system, e.row) << ")/d(" << entry_label(system, e.column)
        << "): analytic " << e.analytic << ", finite difference " << e.finite_difference << " +- "
        << e.error_estimate << ", relative error " << e.relative_error << "\n";
  }
  if (!outside_pattern.empty()) {
    out << "  " << outside_pattern.size() << " significant entries missing from the pattern:\n";
    for (const OutsidePatternEntry& e : outside_pattern) {
      out << "    d(rate of " << entry_label(system, e.row) << ")/d(" << entry_label(system, e.column)
          << ") = " << e.value << " +- " << e.error_estimate << "\n";
    }
  }
  return out.str();
}

}  // namespace wetgrain
