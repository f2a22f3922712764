// A CSV reader that reports errors as FILE:LINE: message, and CSV field quoting.
#pragma once

#include <cstddef>
#include <map>
#include <string>
#include <string_view>
#include <vector>

#include "shapetrack/io/files.h"

namespace shapetrack::io {

/// Reads a whole CSV file with a header row. Fields are split on ','; quoting is supported for
/// fields that contain commas ("..."). Blank lines are skipped.
class CsvTable {
 public:
  /// Throws InputError when the file cannot be read, a required column is missing (named in
  /// the message), or a row has a different field count than the header.
  static CsvTable Read(const std::string& path, const std::vector<std::string>& required_columns);
  static CsvTable Parse(const std::string& text, const std::string& name,
                        const std::vector<std::string>& required_columns);

  std::size_t rows() const { return rows_.size(); }
  bool HasColumn(const std::string& name) const { return index_.count(name) > 0; }
  /// Raw field text.
  const std::string& Field(std::size_t row, const std::string& column) const;
  /// Parses a number; throws InputError("FILE:LINE: column 'c': 'text' is not a number").
  double Number(std::size_t row, const std::string& column) const;
  long long Integer(std::size_t row, const std::string& column) const;
  /// 1-based line number of a row in the file, for messages.
  std::size_t Line(std::size_t row) const { return lines_[row]; }
  const std::string& name() const { return name_; }
  const std::vector<std::string>& header() const { return header_; }

 private:
  std::string name_;
  std::vector<std::string> header_;
  std::map<std::string, std::size_t> index_;
  std::vector<std::vector<std::string>> rows_;
  std::vector<std::size_t> lines_;
};

/// Quotes a CSV field if it contains a comma, quote or newline.
std::string CsvEscape(std::string_view field);

}  // namespace shapetrack::io
