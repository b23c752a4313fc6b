#include "wetgrain/io/csv_writer.hpp"

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <stdexcept>

namespace wetgrain::io {

std::string format_round_trip(double value) {
  if (std::isnan(value)) return "nan";
  if (std::isinf(value)) return value > 0 ? "inf" : "-inf";
  // 17 significant digits always round-trip an IEEE double; fewer often do and read better.
  char text[32];
  for (const char* format : {"%.15g", "%.16g"}) {
    std::snprintf(text, sizeof text, format, value);
    if (std::strtod(text, nullptr) == value) return text;
  }
  std::snprintf(text, sizeof text, "%.17g", value);
  return text;
}

std::string csv_field(const std::string& text) {
  if (text.find_first_of(",\"\r\n") == std::string::npos) return text;
  std::string quoted = "\"";
  for (const char c : text) {
    if (c == '"') quoted += '"';
    quoted += c;
  }
  quoted += '"';
  return quoted;
}

namespace {

void append_comment(std::string& out, const std::string& comment) {
  std::size_t begin = 0;
  for (;;) {
    const std::size_t end = comment.find('\n', begin);
    out += "# ";
    out.append(comment, begin, end == std::string::npos ? std::string::npos : end - begin);
    out += '\n';
    if (end == std::string::npos) return;
    begin = end + 1;
  }
}

}  // namespace

CsvWriter::CsvWriter(const std::string& path, std::vector<std::string> columns,
                     const std::vector<std::string>& comments)
    : file_(path, OnAbandon::keep_temporary), columns_(std::move(columns)) {
  if (columns_.empty()) throw std::invalid_argument("CsvWriter: no columns for '" + path + "'");
  std::string header;
  for (const std::string& comment : comments) append_comment(header, comment);
  for (std::size_t k = 0; k < columns_.size(); ++k) {
    if (k > 0) header += ',';
    header += csv_field(columns_[k]);
  }
  header += '\n';
  file_.write(header);
  file_.flush();
}

void CsvWriter::write_row(const std::vector<double>& values) {
  if (values.size() != columns_.size()) {
    throw std::invalid_argument("CsvWriter: row of " + std::to_string(values.size()) +
                                " values for " + std::to_string(columns_.size()) +
                                " columns in '" + path() + "'");
  }
  row_.clear();
  for (std::size_t k = 0; k < values.size(); ++k) {
    if (k > 0) row_ += ',';
    row_ += format_round_trip(values[k]);
  }
  row_ += '\n';
  file_.write(row_);
  // One system call per row is negligible next to the time steps between output rows.
  file_.flush();
  ++rows_written_;
}

void CsvWriter::append_rows_text(const std::string& text, std::size_t rows) {
  file_.write(text);
  file_.flush();
  rows_written_ += rows;
}

void CsvWriter::finish() { file_.commit(); }

void write_units_csv(const std::string& path,
                     const std::vector<std::pair<std::string, std::string>>& column_units) {
  std::string content = "column,unit\n";
  for (const auto& [column, unit] : column_units) {
    content += csv_field(column);
    content += ',';
    content += csv_field(unit);
    content += '\n';
  }
  write_file_atomically(path, content);
}

}  // namespace wetgrain::io
