#pragma once
// A CSV file's columns as one table (issue 18: no column addressed by number): the header line,
// the rows and a gnuplot script's column numbers all come from it.  Header-only.
#include <cstddef>
#include <ostream>
#include <stdexcept>
#include <string>
#include <vector>

namespace rubblequake::output {

/// One column of a CSV file: the field of its header line and how a row writes its value (into
/// the stream as it is, so the stream's precision applies).  A CSV's columns are a
/// std::vector<CsvColumn<Row>> in order; its gnuplot script takes the column numbers from the
/// same table by name (csv_column).
template <class Row>
struct CsvColumn {
  std::string name;
  void (*write)(std::ostream&, const Row&);
};

/// The header line of `columns`: their names joined by commas, without the newline.
template <class Row>
std::string csv_header(const std::vector<CsvColumn<Row>>& columns) {
  std::string h;
  for (std::size_t k = 0; k < columns.size(); ++k) h += (k ? "," : "") + columns[k].name;
  return h;
}

/// Writes one row of `columns` (comma-separated, then a newline).
template <class Row>
void write_csv_row(std::ostream& out, const std::vector<CsvColumn<Row>>& columns, const Row& row) {
  for (std::size_t k = 0; k < columns.size(); ++k) {
    if (k) out << ',';
    columns[k].write(out, row);
  }
  out << "\n";
}

/// Writes the header line of `columns` and then one line per row.
template <class Row>
void write_csv(std::ostream& out, const std::vector<CsvColumn<Row>>& columns, const std::vector<Row>& rows) {
  out << csv_header(columns) << "\n";
  for (const Row& r : rows) write_csv_row(out, columns, r);
}

/// The 1-based number of the column `name` (gnuplot's `using N` or `$N`); std::invalid_argument
/// when the table has no such column.
template <class Row>
int csv_column(const std::vector<CsvColumn<Row>>& columns, const std::string& name) {
  for (std::size_t k = 0; k < columns.size(); ++k)
    if (name == columns[k].name) return static_cast<int>(k) + 1;
  throw std::invalid_argument("no CSV column '" + name + "'");
}
}  // namespace rubblequake::output
