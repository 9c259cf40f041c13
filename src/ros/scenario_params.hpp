// Scenario keys as a node's private ROS parameters (docs/ros.md): ~swarm/model/max_speed is the
// scenario's swarm.model.max_speed, taken as the override `--set swarm.model.max_speed=VALUE` would be.
#pragma once

#include <ros/ros.h>

#include <cstdio>
#include <span>
#include <string>
#include <vector>

#include "uvswarm/world/yaml_reader.hpp"

namespace uvswarm::ros1 {

// A scenario key as a parameter name: swarm.model.max_speed -> swarm/model/max_speed.
inline std::string slashed(std::string key) {
  for (char& c : key) c = c == '.' ? '/' : c;
  return key;
}

// The loader's error about an override ("--set k=v: ...") as one about the parameter ("~k (v): ...").
inline world::InputError as_parameter_error(const world::InputError& e) {
  const std::string m = e.what(), set = "--set ";
  const auto eq = m.find('='), colon = m.find(": ");
  if (m.rfind(set, 0) != 0 || eq == std::string::npos || colon == std::string::npos || eq > colon) return e;
  return world::InputError("~" + slashed(m.substr(set.size(), eq - set.size())) + " (" + m.substr(eq + 1, colon - eq - 1) + ")" +
                           m.substr(colon));
}

// A parameter's value as YAML text (what `--set key=value` takes).
inline std::string yaml_of(XmlRpc::XmlRpcValue& v, const std::string& key) {
  switch (v.getType()) {
    case XmlRpc::XmlRpcValue::TypeBoolean: return static_cast<bool>(v) ? "true" : "false";
    case XmlRpc::XmlRpcValue::TypeInt: return std::to_string(static_cast<int>(v));
    case XmlRpc::XmlRpcValue::TypeDouble: {
      char buf[32];
      std::snprintf(buf, sizeof buf, "%.17g", static_cast<double>(v));
      return buf;
    }
    case XmlRpc::XmlRpcValue::TypeString: return static_cast<std::string>(v);
    case XmlRpc::XmlRpcValue::TypeArray: {
      std::string s = "[";
      for (int i = 0; i < v.size(); ++i) s += (i ? ", " : "") + yaml_of(v[i], key);
      return s + "]";
    }
    default: throw world::InputError("~" + key + ": expected a number, a bool, a string or a list");
  }
}

// A parameter subtree as "dotted.key=value" overrides.
inline void flatten(const std::string& key, XmlRpc::XmlRpcValue& v, std::vector<std::string>& sets) {
  if (v.getType() == XmlRpc::XmlRpcValue::TypeStruct) {
    for (auto& [name, child] : v) flatten(key + "." + name, child, sets);
    return;
  }
  sets.push_back(key + "=" + yaml_of(v, slashed(key)));
}

/// The private parameters under these top-level scenario sections, as "dotted.key=value" overrides.
inline std::vector<std::string> scenario_sets(const ros::NodeHandle& pnh, std::span<const char* const> sections) {
  std::vector<std::string> sets;
  for (const char* section : sections) {
    XmlRpc::XmlRpcValue v;
    if (pnh.getParam(section, v)) flatten(section, v, sets);
  }
  return sets;
}

}  // namespace uvswarm::ros1
