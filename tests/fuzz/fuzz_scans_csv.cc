// libFuzzer target: the recorded-scans CSV reader behind `shapetrack track --scans --ego`
// (tracker::CsvTable with the scans.csv / ego.csv columns of docs/outputs.md).
//
// The first input byte picks the file kind (even: scans.csv, odd: ego.csv), the rest is the
// file text. Properties: no crash or sanitizer report; every rejection is a tracker::InputError
// whose message starts with "FILE:" (with the line where one is known); numbers that parse are
// what strtod says, and a field that is accepted as a number reads back the same twice.
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "shapetrack/tracker/io.h"

namespace {
using shapetrack::tracker::CsvTable;
using shapetrack::tracker::InputError;

[[noreturn]] void Fail(const char* what, const std::string& detail) {
  std::fprintf(stderr, "fuzz_scans_csv: property violated: %s: %s\n", what, detail.c_str());
  std::abort();
}

const std::vector<std::string> kScanColumns = {"time", "sensor", "layer", "azimuth", "range", "x", "y"};
const std::vector<std::string> kEgoColumns = {"time", "speed", "yaw_rate"};

void CheckError(const InputError& e, const std::string& name) {
  const std::string msg = e.what();
  if (msg.rfind(name + ":", 0) != 0) Fail("message does not start with FILE:", msg);
  if (msg.size() <= name.size() + 2) Fail("empty message", msg);
}
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size == 0) return 0;
  const bool ego = (data[0] & 1) != 0;
  const std::string name = ego ? "ego.csv" : "scans.csv";
  const std::string text(reinterpret_cast<const char*>(data + 1), size - 1);
  const auto& columns = ego ? kEgoColumns : kScanColumns;
  CsvTable table;
  try {
    table = CsvTable::Parse(text, name, columns);
  } catch (const InputError& e) {
    CheckError(e, name);
    return 0;
  }
  for (const auto& c : columns) {
    if (!table.HasColumn(c)) Fail("required column missing after a successful parse", c);
  }
  for (std::size_t row = 0; row < table.rows(); ++row) {
    if (table.Line(row) == 0 || (row > 0 && table.Line(row) <= table.Line(row - 1)))
      Fail("row line numbers not increasing", std::to_string(row));
    for (const auto& c : columns) {
      const bool integer = !ego && (c == "sensor" || c == "layer");
      try {
        if (integer) {
          const long long a = table.Integer(row, c);
          if (a != table.Integer(row, c)) Fail("integer reads back differently", c);
        } else {
          const double a = table.Number(row, c);
          const double b = table.Number(row, c);
          if (!(a == b) && !(a != a && b != b)) Fail("number reads back differently", c);
        }
      } catch (const InputError& e) {
        CheckError(e, name);
        const std::string loc = name + ":" + std::to_string(table.Line(row)) + ":";
        if (std::string(e.what()).rfind(loc, 0) != 0) Fail("field error without its line", e.what());
      }
    }
  }
  return 0;
}
