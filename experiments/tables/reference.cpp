#include "experiments/tables/reference.h"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <filesystem>
#include <sstream>
#include <stdexcept>
#include <vector>

#include "config/yaml_node_info.h"

namespace mdqn::experiments {

namespace {

bool parse_double(const std::string& s, double& out) {
  const auto res = std::from_chars(s.data(), s.data() + s.size(), out);
  return res.ec == std::errc() && res.ptr == s.data() + s.size() && std::isfinite(out);
}

std::string format_clip_plain(double clip) {
  std::ostringstream ss;
  ss << clip;
  return ss.str();
}

}  // namespace

std::string ReferenceSpec::to_string() const { return model + ":" + format_clip_plain(clip) + ":" + variant; }

bool same_clip(double a, double b) { return std::fabs(a - b) <= 1e-9 * std::max(1.0, std::fabs(a) + std::fabs(b)); }

ReferenceSpec parse_reference(const std::string& text) {
  const std::string expected = "reference: expected MODEL:CLIP or MODEL:CLIP:VARIANT (e.g. mamba:0.5), got '" + text + "'";
  std::vector<std::string> parts;
  std::size_t start = 0;
  while (true) {
    const std::size_t colon = text.find(':', start);
    parts.push_back(text.substr(start, colon == std::string::npos ? std::string::npos : colon - start));
    if (colon == std::string::npos) break;
    start = colon + 1;
  }
  if (parts.size() < 2 || parts.size() > 3 || parts[0].empty()) throw std::invalid_argument(expected);
  ReferenceSpec r;
  r.model = parts[0];
  if (!parse_double(parts[1], r.clip) || r.clip < 0) {
    throw std::invalid_argument(expected + " (CLIP must be a number >= 0)");
  }
  if (parts.size() == 3) {
    if (parts[2].empty()) throw std::invalid_argument(expected);
    r.variant = parts[2];
  }
  return r;
}

std::optional<ReferenceSpec> read_sweep_reference(const std::string& sweep_yaml_path) {
  if (!std::filesystem::exists(sweep_yaml_path)) return std::nullopt;
  YAML::Node root;
  try {
    root = YAML::LoadFile(sweep_yaml_path);
  } catch (const YAML::Exception& e) {
    throw std::invalid_argument(sweep_yaml_path + ":" + std::to_string(e.mark.line + 1) + ": " + e.msg);
  }
  // `mdqn sweep` writes the spec under a top-level `sweep:` key; a hand-written file may not.
  YAML::Node ref;
  if (root.IsMap() && root["sweep"] && root["sweep"].IsMap() && root["sweep"]["reference"]) {
    ref = root["sweep"]["reference"];
  } else if (root.IsMap() && root["reference"]) {
    ref = root["reference"];
  } else {
    return std::nullopt;
  }
  const std::string where = sweep_yaml_path + ":" + std::to_string(config::yaml_line_of(ref)) + ": reference";
  try {
    if (ref.IsScalar()) return parse_reference(ref.as<std::string>());
    if (!ref.IsMap()) throw std::invalid_argument("expected a string MODEL:CLIP[:VARIANT] or a map {model, clip, variant}");
    ReferenceSpec r;
    for (const auto& kv : ref) {
      const std::string key = kv.first.as<std::string>();
      if (key != "model" && key != "clip" && key != "variant") {
        throw std::invalid_argument("unknown key '" + key + "' (expected model, clip, variant)");
      }
    }
    if (!ref["model"] || !ref["clip"]) throw std::invalid_argument("expected keys model and clip");
    r.model = ref["model"].as<std::string>();
    const std::string clip = ref["clip"].as<std::string>();
    if (!parse_double(clip, r.clip) || r.clip < 0) {
      throw std::invalid_argument("clip: expected a number >= 0, got '" + clip + "'");
    }
    if (ref["variant"]) r.variant = ref["variant"].as<std::string>();
    return r;
  } catch (const std::invalid_argument& e) {
    throw std::invalid_argument(where + ": " + e.what());
  } catch (const YAML::Exception& e) {
    throw std::invalid_argument(where + ": " + e.msg);
  }
}

}  // namespace mdqn::experiments
