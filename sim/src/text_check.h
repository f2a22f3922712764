// Private to sim: the text checks every YAML loader of sim runs before parsing (scenarios,
// tracker configs), so a binary or mis-encoded file is reported with its location.
#pragma once

#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <optional>
#include <string>

#include "shapetrack/io/files.h"
#include "shapetrack/sim/scenario.h"

namespace shapetrack::sim::internal {

// Location (1-based line and column) and description of the first NUL byte or invalid UTF-8
// sequence in `text`; empty message if the text is clean.
struct TextProblem { int line = 0, column = 0; std::string message; };
inline TextProblem FindBadText(const std::string& text) {
  TextProblem p;
  int line = 1, col = 1;
  const auto* b = reinterpret_cast<const unsigned char*>(text.data());
  const std::size_t n = text.size();
  for (std::size_t i = 0; i < n;) {
    const unsigned char c = b[i];
    std::size_t len = 0;
    if (c == 0) {
      p = {line, col, "the file contains a NUL byte (binary data, not a YAML text file)"};
      return p;
    }
    if (c < 0x80) len = 1;
    else if (c >= 0xC2 && c <= 0xDF) len = 2;
    else if (c >= 0xE0 && c <= 0xEF) len = 3;
    else if (c >= 0xF0 && c <= 0xF4) len = 4;
    bool good = len > 0 && i + len <= n;
    for (std::size_t k = 1; good && k < len; ++k) good = (b[i + k] & 0xC0) == 0x80;
    if (good && len == 3) {
      if (c == 0xE0 && b[i + 1] < 0xA0) good = false;  // overlong
      if (c == 0xED && b[i + 1] >= 0xA0) good = false;  // surrogate
    }
    if (good && len == 4) {
      if (c == 0xF0 && b[i + 1] < 0x90) good = false;
      if (c == 0xF4 && b[i + 1] >= 0x90) good = false;
    }
    if (!good) {
      char hex[8];
      std::snprintf(hex, sizeof hex, "0x%02X", static_cast<unsigned>(c));
      p = {line, col, std::string("the file is not valid UTF-8 (bad byte ") + hex + ")"};
      return p;
    }
    if (c == '\n') { ++line; col = 1; } else { ++col; }
    i += len;
  }
  return p;
}

// The whole text of a YAML file for a loader, or the one problem a loader reports instead:
// "cannot open the file", or "the file is too large (N bytes; the limit is LIMIT)" for a file
// over `max_bytes`, checked before reading so a huge file is never read.
inline std::optional<Diagnostic> ReadYamlText(const std::string& path, std::uintmax_t max_bytes,
                                              const std::string& limit, std::string* text) {
  std::error_code ec;
  const auto size = std::filesystem::file_size(path, ec);
  if (!ec && size > max_bytes)
    return Diagnostic{path, 1, 1, "", "the file is too large (" + std::to_string(size) + " bytes; the limit is " + limit + ")"};
  try {
    *text = io::ReadFile(path);
  } catch (const io::InputError&) {
    return Diagnostic{path, 0, 0, "", "cannot open the file"};
  }
  return std::nullopt;
}

}  // namespace shapetrack::sim::internal
