// The one way options structs report problems, in every library (tracker, sim, eval, render,
// tools). Each XxxOptions::Validate() collects its problems in an OptionErrors and returns
// Join(): "key.path: message" items joined with "; ", empty if the options are valid. A member
// struct's problems are nested under the member's name ("segmentation.dbscan.radial_eps: ...").
// Code that cannot go on with invalid options throws through ThrowIfInvalid, the one place
// where the collected text becomes an exception.
#pragma once

#include <string>
#include <vector>

namespace shapetrack::tracker {

/// Collects "key.path: message" problems in the order they are found.
class OptionErrors {
 public:
  /// Records "key: message" unless `ok`.
  void Check(bool ok, const std::string& key, const std::string& message) {
    if (!ok) Add(key, message);
  }
  /// Records "key: message".
  void Add(const std::string& key, const std::string& message);
  /// Records every item of a member's Validate() text ("a: x; b: y") as "prefix.a: x; prefix.b: y".
  /// Empty `member_errors` records nothing.
  void Nest(const std::string& prefix, const std::string& member_errors);

  bool empty() const { return items_.empty(); }
  /// The items, each "key.path: message".
  const std::vector<std::string>& items() const { return items_; }
  /// The items joined with "; " (what Validate() returns); empty if there are none.
  std::string Join() const;

 private:
  std::vector<std::string> items_;
};

/// Splits a Validate() text into its "key.path: message" items (inverse of OptionErrors::Join).
std::vector<std::string> SplitOptionErrors(const std::string& errors);

/// Throws std::invalid_argument("<what>: <errors>") if `errors` (a Validate() text) is not empty;
/// e.g. ThrowIfInvalid("kalman options", options.Validate()).
void ThrowIfInvalid(const std::string& what, const std::string& errors);

}  // namespace shapetrack::tracker
