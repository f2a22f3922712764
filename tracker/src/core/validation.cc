#include "shapetrack/tracker/core/validation.h"

#include <stdexcept>

namespace shapetrack::tracker {

namespace {
constexpr const char* kSeparator = "; ";
}  // namespace

void OptionErrors::Add(const std::string& key, const std::string& message) {
  items_.push_back(key + ": " + message);
}

void OptionErrors::Nest(const std::string& prefix, const std::string& member_errors) {
  for (const std::string& item : SplitOptionErrors(member_errors)) items_.push_back(prefix + "." + item);
}

std::string OptionErrors::Join() const {
  std::string out;
  for (const std::string& item : items_) {
    if (!out.empty()) out += kSeparator;
    out += item;
  }
  return out;
}

std::vector<std::string> SplitOptionErrors(const std::string& errors) {
  std::vector<std::string> items;
  std::size_t start = 0;
  while (start < errors.size()) {
    std::size_t end = errors.find(kSeparator, start);
    if (end == std::string::npos) end = errors.size();
    items.push_back(errors.substr(start, end - start));
    start = end + 2;
  }
  return items;
}

void ThrowIfInvalid(const std::string& what, const std::string& errors) {
  if (!errors.empty()) throw std::invalid_argument(what + ": " + errors);
}

}  // namespace shapetrack::tracker
