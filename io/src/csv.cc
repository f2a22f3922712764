#include "shapetrack/io/csv.h"

#include <cstdlib>

namespace shapetrack::io {

std::string CsvEscape(std::string_view field) {
  if (field.find_first_of(",\"\n\r") == std::string_view::npos) return std::string(field);
  std::string out = "\"";
  for (char c : field) {
    if (c == '"') out += '"';
    out += c;
  }
  out += '"';
  return out;
}

namespace {
// Splits one CSV record; returns false on an unterminated quote.
bool SplitRecord(const std::string& line, std::vector<std::string>& fields) {
  fields.clear();
  std::string cur;
  bool quoted = false;
  for (std::size_t i = 0; i < line.size(); ++i) {
    const char c = line[i];
    if (quoted) {
      if (c == '"') {
        if (i + 1 < line.size() && line[i + 1] == '"') {
          cur += '"';
          ++i;
        } else {
          quoted = false;
        }
      } else {
        cur += c;
      }
    } else if (c == '"') {
      quoted = true;
    } else if (c == ',') {
      fields.push_back(cur);
      cur.clear();
    } else {
      cur += c;
    }
  }
  fields.push_back(cur);
  return !quoted;
}
}  // namespace

CsvTable CsvTable::Read(const std::string& path, const std::vector<std::string>& required) {
  return Parse(ReadFile(path), path, required);
}

CsvTable CsvTable::Parse(const std::string& text, const std::string& name,
                         const std::vector<std::string>& required) {
  CsvTable t;
  t.name_ = name;
  std::size_t pos = 0, line_no = 0;
  bool have_header = false;
  std::vector<std::string> fields;
  while (pos <= text.size()) {
    std::size_t end = text.find('\n', pos);
    if (end == std::string::npos) end = text.size();
    std::string line = text.substr(pos, end - pos);
    pos = end + 1;
    ++line_no;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line.find('\0') != std::string::npos)
      throw InputError(name, line_no, "binary data (NUL byte) in a text file");
    if (line.find_first_not_of(" \t") == std::string::npos) {
      if (end == text.size()) break;
      continue;
    }
    if (!SplitRecord(line, fields)) throw InputError(name, line_no, "unterminated quoted field");
    if (!have_header) {
      for (auto& f : fields) {
        const auto b = f.find_first_not_of(" \t"), e = f.find_last_not_of(" \t");
        f = b == std::string::npos ? "" : f.substr(b, e - b + 1);
        if (t.index_.count(f)) throw InputError(name, line_no, "duplicate column '" + f + "'");
        t.index_[f] = t.header_.size();
        t.header_.push_back(f);
      }
      have_header = true;
      for (const auto& r : required)
        if (!t.index_.count(r)) throw InputError(name, line_no, "missing column '" + r + "'");
    } else {
      if (fields.size() != t.header_.size())
        throw InputError(name, line_no,
                         "expected " + std::to_string(t.header_.size()) + " fields, found " +
                             std::to_string(fields.size()));
      t.rows_.push_back(fields);
      t.lines_.push_back(line_no);
    }
    if (end == text.size()) break;
  }
  if (!have_header) throw InputError(name, 0, "empty file: no header row");
  return t;
}

const std::string& CsvTable::Field(std::size_t row, const std::string& column) const {
  const auto it = index_.find(column);
  if (it == index_.end()) throw InputError(name_, 0, "missing column '" + column + "'");
  return rows_.at(row)[it->second];
}

double CsvTable::Number(std::size_t row, const std::string& column) const {
  const std::string& s = Field(row, column);
  errno = 0;
  char* end = nullptr;
  const double v = std::strtod(s.c_str(), &end);
  if (s.empty() || end == s.c_str() || *end != '\0' || errno == ERANGE)
    throw InputError(name_, lines_[row], "column '" + column + "': '" + s + "' is not a number");
  return v;
}

long long CsvTable::Integer(std::size_t row, const std::string& column) const {
  const std::string& s = Field(row, column);
  errno = 0;
  char* end = nullptr;
  const long long v = std::strtoll(s.c_str(), &end, 10);
  if (s.empty() || end == s.c_str() || *end != '\0' || errno == ERANGE)
    throw InputError(name_, lines_[row], "column '" + column + "': '" + s + "' is not an integer");
  return v;
}

}  // namespace shapetrack::io
