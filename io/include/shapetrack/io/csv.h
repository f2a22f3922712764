// A CSV reader that reports errors as FILE:LINE: message, and CSV field quoting.
#pragma once

#include <cstddef>
#include <functional>
#include <map>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "shapetrack/io/files.h"

namespace shapetrack::io {

/// Reads a whole CSV file with a header row. Fields are split on ','; quoting is supported for
/// fields that contain commas ("..."). Blank lines are skipped.
class CsvTable;

/// One data row of a CSV file as CsvTable::Stream hands it over: valid during the callback.
class CsvRow {
 public:
  const std::string& Field(std::size_t column) const { return (*fields_)[column]; }
  double Number(std::size_t column) const;
  long long Integer(std::size_t column) const;
  std::size_t line() const { return line_; }

 private:
  friend class CsvTable;
  const CsvTable* table_ = nullptr;
  const std::vector<std::string>* fields_ = nullptr;
  std::size_t line_ = 0;
};

class CsvTable {
 public:
  /// Throws InputError when the file cannot be read, a required column is missing (named in
  /// the message), or a row has a different field count than the header.
  static CsvTable Read(const std::string& path, const std::vector<std::string>& required_columns);
  static CsvTable Parse(const std::string& text, const std::string& name,
                        const std::vector<std::string>& required_columns);

  std::size_t rows() const { return lines_.size(); }
  bool HasColumn(const std::string& name) const { return index_.count(name) > 0; }
  /// Index of a column (for the by-index accessors of a reader's hot loop); throws
  /// InputError("missing column 'c'") like the by-name accessors.
  std::size_t Column(const std::string& column) const;
  /// Raw field text.
  const std::string& Field(std::size_t row, const std::string& column) const;
  const std::string& Field(std::size_t row, std::size_t column) const { return cells_[row * header_.size() + column]; }
  /// Parses a number; throws InputError("FILE:LINE: column 'c': 'text' is not a number").
  double Number(std::size_t row, const std::string& column) const;
  double Number(std::size_t row, std::size_t column) const;
  long long Integer(std::size_t row, const std::string& column) const;
  long long Integer(std::size_t row, std::size_t column) const;
  /// 1-based line number of a row in the file, for messages.
  std::size_t Line(std::size_t row) const { return lines_[row]; }
  const std::string& name() const { return name_; }
  /// Reads a file row by row without keeping its rows: `header` (a CsvTable with the header
  /// and no rows: Column, HasColumn) is called once, then `row` for every data row, with the
  /// same checks and messages as Read. For files with a row per return (scans.csv).
  template <typename HeaderFn, typename RowFn>
  static void Stream(const std::string& path, const std::vector<std::string>& required_columns,
                     HeaderFn&& header, RowFn&& row);
  /// Stream over `text` already read, named `name` in messages (line numbers are its lines).
  template <typename HeaderFn, typename RowFn>
  static void StreamText(const std::string& text, const std::string& name, const std::vector<std::string>& required_columns,
                         HeaderFn&& header, RowFn&& row);
  /// The messages of Number / Integer for a field of this table's column.
  double ParseNumber(const std::string& field, std::size_t line, std::size_t column) const;
  long long ParseInteger(const std::string& field, std::size_t line, std::size_t column) const;
  const std::vector<std::string>& header() const { return header_; }

 private:
  std::string name_;
  std::vector<std::string> header_;
  std::map<std::string, std::size_t> index_;
  std::vector<std::string> cells_;  ///< row-major, header_.size() per row
  /// The one parser of Read, Parse and Stream: fills the header of `t`, then calls
  /// on_row(fields, line) per data row. `on_header` runs after the header checks.
  static void ParseText(const std::string& text, const std::string& name,
                        const std::vector<std::string>& required, CsvTable& t,
                        const std::function<void()>& on_header,
                        const std::function<void(std::vector<std::string>&, std::size_t)>& on_row);
  std::vector<std::size_t> lines_;
};

inline double CsvRow::Number(std::size_t column) const { return table_->ParseNumber(Field(column), line_, column); }
inline long long CsvRow::Integer(std::size_t column) const {
  return table_->ParseInteger(Field(column), line_, column);
}

template <typename HeaderFn, typename RowFn>
void CsvTable::Stream(const std::string& path, const std::vector<std::string>& required_columns,
                      HeaderFn&& header, RowFn&& row) {
  StreamText(ReadFile(path), path, required_columns, std::forward<HeaderFn>(header), std::forward<RowFn>(row));
}

template <typename HeaderFn, typename RowFn>
void CsvTable::StreamText(const std::string& text, const std::string& name, const std::vector<std::string>& required_columns,
                          HeaderFn&& header, RowFn&& row) {
  CsvTable t;
  CsvRow r;
  r.table_ = &t;
  ParseText(text, name, required_columns, t, [&] { header(static_cast<const CsvTable&>(t)); },
            [&](std::vector<std::string>& fields, std::size_t line) {
              r.fields_ = &fields;
              r.line_ = line;
              row(static_cast<const CsvRow&>(r));
            });
}

/// Quotes a CSV field if it contains a comma, quote or newline.
std::string CsvEscape(std::string_view field);

}  // namespace shapetrack::io
