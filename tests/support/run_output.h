#pragma once
// A run's metrics.csv and summary.json without their wall-clock fields (the sps column and
// wall_seconds), which legitimately differ between two runs that are otherwise byte-identical.
#include <sstream>
#include <string>

namespace mdqn::testing {

inline std::string without_timing_csv(const std::string& csv) {
  std::stringstream in(csv), out;
  for (std::string line; std::getline(in, line);) out << line.substr(0, line.rfind(',')) << "\n";
  return out.str();
}

inline std::string without_wall(const std::string& json) { return json.substr(0, json.find("\"wall_seconds\"")); }

}  // namespace mdqn::testing
