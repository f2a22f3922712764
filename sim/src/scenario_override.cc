// Scenario variants by key path (`mc --sweep`): the file's YAML tree with some values replaced.
// The loader stays the one judge of what a scenario may hold; this only finds and sets nodes.
#include <yaml-cpp/yaml.h>

#include <cctype>
#include <string>
#include <vector>

#include "shapetrack/sim/scenario.h"

namespace shapetrack::sim {
namespace {

// One step of a key path: a map key, optionally followed by list selectors ([2], [oncoming], [*]).
struct PathStep {
  std::string key;
  std::vector<std::string> selectors;
};

// Splits "objects[oncoming].motion.segments[1].yaw_rate_deg"; "" on success, else the problem.
std::string ParseKeyPath(const std::string& path, std::vector<PathStep>* steps) {
  steps->clear();
  std::size_t i = 0;
  while (i < path.size()) {
    PathStep step;
    while (i < path.size() && path[i] != '.' && path[i] != '[') step.key += path[i++];
    if (step.key.empty()) return "an empty key name at character " + std::to_string(i + 1);
    while (i < path.size() && path[i] == '[') {
      const std::size_t close = path.find(']', i);
      if (close == std::string::npos) return "a '[' without its ']'";
      const std::string sel = path.substr(i + 1, close - i - 1);
      if (sel.empty()) return "an empty [] after '" + step.key + "'";
      step.selectors.push_back(sel);
      i = close + 1;
    }
    steps->push_back(step);
    if (i < path.size()) {
      if (path[i] != '.') return "expected '.' or '[' at character " + std::to_string(i + 1);
      ++i;
      if (i == path.size()) return "the key path ends with '.'";
    }
  }
  if (steps->empty()) return "an empty key path";
  return "";
}

bool AllDigits(const std::string& s) {
  if (s.empty()) return false;
  for (char c : s)
    if (!std::isdigit(static_cast<unsigned char>(c))) return false;
  return true;
}

// The items of list `list` that `sel` names: an index, an id, or every item ("*").
std::string SelectItems(const YAML::Node& list, const std::string& where, const std::string& sel,
                        std::vector<YAML::Node>* out) {
  if (!list.IsSequence()) return where + " is not a list";
  if (sel == "*") {
    for (std::size_t k = 0; k < list.size(); ++k) out->push_back(list[k]);
    if (list.size() == 0) return where + " is an empty list";
    return "";
  }
  if (AllDigits(sel)) {
    const std::size_t k = std::stoul(sel);
    if (k >= list.size())
      return where + " has " + std::to_string(list.size()) + " item" + (list.size() == 1 ? "" : "s") +
             ", so no [" + sel + "]";
    out->push_back(list[k]);
    return "";
  }
  std::string ids;
  for (std::size_t k = 0; k < list.size(); ++k) {
    const YAML::Node item = list[k];
    if (!item.IsMap() || !item["id"] || !item["id"].IsScalar()) continue;
    const std::string id = item["id"].Scalar();
    if (id == sel) {
      out->push_back(item);
      return "";
    }
    ids += (ids.empty() ? "" : ", ") + id;
  }
  return where + " has no item with id '" + sel + "'" + (ids.empty() ? "" : " (ids: " + ids + ")");
}

// Sets the value at `steps` under every node of `nodes`.
std::string SetAt(std::vector<YAML::Node> nodes, const std::vector<PathStep>& steps, const YAML::Node& value) {
  std::string where;
  for (std::size_t s = 0; s < steps.size(); ++s) {
    const PathStep& step = steps[s];
    const bool last = s + 1 == steps.size();
    where += (where.empty() ? "" : ".") + step.key;
    std::vector<YAML::Node> next;
    for (YAML::Node& n : nodes) {
      if (!n.IsMap()) {
        if (n.IsDefined() && !n.IsNull()) return (s == 0 ? std::string("the scenario") : where.substr(0, where.rfind('.'))) +
                                " is not a map";
        n = YAML::Node(YAML::NodeType::Map);
      }
      if (last && step.selectors.empty()) {
        n[step.key] = YAML::Clone(value);
        continue;
      }
      YAML::Node child = n[step.key];  // created (null) if missing: a map below is made on demand
      if (!step.selectors.empty()) {
        if (!child.IsDefined() || child.IsNull()) return where + " is not in the scenario file, so it has no items";
        std::vector<YAML::Node> items{child};
        std::string at = where;
        for (const std::string& sel : step.selectors) {
          std::vector<YAML::Node> picked;
          for (const YAML::Node& list : items)
            if (std::string e = SelectItems(list, at, sel, &picked); !e.empty()) return e;
          items.swap(picked);  // never Node::operator=: it assigns the node's content
          at += "[" + sel + "]";
        }
        if (last) {
          return "a list item cannot be replaced whole; name a key inside it (" + at + ".KEY)";
        }
        for (YAML::Node& item : items) next.push_back(item);
      } else {
        next.push_back(child);
      }
    }
    if (!step.selectors.empty()) {
      std::string sels;
      for (const std::string& sel : step.selectors) sels += "[" + sel + "]";
      where += sels;
    }
    nodes.swap(next);  // (vector assignment would assign the nodes' contents)
  }
  return "";
}

}  // namespace

OverrideResult OverrideScenarioText(const std::string& yaml, const std::vector<ScenarioOverride>& overrides) {
  OverrideResult r;
  YAML::Node root;
  try {
    root = YAML::Load(yaml);
  } catch (const YAML::Exception& e) {
    r.error = "the scenario is not valid YAML: " + e.msg;
    return r;
  }
  if (root.IsNull()) root = YAML::Node(YAML::NodeType::Map);
  for (const ScenarioOverride& o : overrides) {
    std::vector<PathStep> steps;
    if (std::string e = ParseKeyPath(o.key_path, &steps); !e.empty()) {
      r.error = o.key_path + ": not a key path: " + e;
      return r;
    }
    YAML::Node value;
    try {
      value = YAML::Load(o.value);
    } catch (const YAML::Exception& e) {
      r.error = o.key_path + ": the value '" + o.value + "' is not YAML: " + e.msg;
      return r;
    }
    if (!value.IsDefined() || value.IsNull()) {
      r.error = o.key_path + ": an empty value";
      return r;
    }
    if (std::string e = SetAt({root}, steps, value); !e.empty()) {
      r.error = o.key_path + ": " + e;
      return r;
    }
  }
  YAML::Emitter out;
  out << root;
  if (!out.good()) {
    r.error = "the scenario could not be written back: " + out.GetLastError();
    return r;
  }
  r.yaml = std::string(out.c_str()) + "\n";
  return r;
}

}  // namespace shapetrack::sim
