#pragma once
// Integers read from JSON files (run folders, Monte-Carlo run files): one rule for every reader.
//
// nlohmann's get<int>() converts a float with a cast, undefined behaviour for 9.1e100 (found by
// fuzz_run_folder), and truncates 2.5 silently. A field that must be an integer is therefore
// taken only when the document holds an integer and the value fits the target type.

#include <cstdint>
#include <limits>
#include <type_traits>

namespace shapetrack::io {

/// True if the JSON value `v` (any nlohmann basic_json) is an integer that fits T.
template <typename T, typename Json>
bool JsonIntegerFits(const Json& v) {
  static_assert(std::is_integral_v<T> && !std::is_same_v<T, bool>, "an integer type");
  if (!v.is_number_integer()) return false;
  if (v.is_number_unsigned())
    return v.template get<std::uint64_t>() <= static_cast<std::uint64_t>(std::numeric_limits<T>::max());
  const std::int64_t x = v.template get<std::int64_t>();
  if constexpr (std::is_unsigned_v<T>) {
    return x >= 0 && static_cast<std::uint64_t>(x) <= static_cast<std::uint64_t>(std::numeric_limits<T>::max());
  } else {
    return x >= static_cast<std::int64_t>(std::numeric_limits<T>::min()) &&
           x <= static_cast<std::int64_t>(std::numeric_limits<T>::max());
  }
}

}  // namespace shapetrack::io
