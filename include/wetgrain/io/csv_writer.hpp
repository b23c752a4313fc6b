#pragma once
// Streaming CSV table (timeseries.csv) and its units side-table.
//
// Layout:   # comment lines
//           column,names
//           rows of numbers, each printed so that strtod reads back the identical double
// The table is written to "<path>.tmp-<pid>" while the run goes on and renamed onto <path> by
// finish(), so a file under the final name is always complete. A writer destroyed without
// finish() (an exception, a diverged run) keeps the temporary, which then holds every row
// written so far, under a name that cannot be mistaken for a result.
#include <cstddef>
#include <string>
#include <utility>
#include <vector>

#include "wetgrain/io/atomic_file.hpp"

namespace wetgrain::io {

// The shortest of %.15g, %.16g, %.17g that reads back exactly; "nan", "inf", "-inf" otherwise.
// Uses the C locale's conventions (the program never changes LC_NUMERIC).
std::string format_round_trip(double value);

// A CSV field: as is, or double-quoted (quotes doubled) when it holds a comma, quote or newline.
std::string csv_field(const std::string& text);

class CsvWriter {
 public:
  // Writes the comments (one "# " line per line of each comment) and the header row at once.
  // Throws std::invalid_argument for no columns, std::runtime_error when the file cannot be made.
  CsvWriter(const std::string& path, std::vector<std::string> columns,
            const std::vector<std::string>& comments = {});

  // One row; values.size() must equal the number of columns (std::invalid_argument otherwise).
  // Every row reaches the kernel at once, so a run killed by a signal loses no finished row.
  void write_row(const std::vector<double>& values);
  // Rows written by an earlier process, as text (whole lines), for a resumed run.
  void append_rows_text(const std::string& text, std::size_t rows);
  // Renames the table onto its final path (fsync first). No row can be added afterwards.
  void finish();

  const std::string& path() const { return file_.path(); }
  const std::string& temporary_path() const { return file_.temporary_path(); }
  const std::vector<std::string>& columns() const { return columns_; }
  std::size_t rows_written() const { return rows_written_; }
  bool finished() const { return file_.committed(); }

 private:
  AtomicFile file_;
  std::vector<std::string> columns_;
  std::size_t rows_written_ = 0;
  std::string row_;  // reused to avoid an allocation per row
};

// "column,unit" then one row per pair, written atomically, e.g. {{"time", "s"}, {"p", "Pa"}}.
void write_units_csv(const std::string& path,
                     const std::vector<std::pair<std::string, std::string>>& column_units);

}  // namespace wetgrain::io
