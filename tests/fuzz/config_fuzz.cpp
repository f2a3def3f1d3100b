// libFuzzer harness: arbitrary bytes as an experiment YAML -> load_experiment, the path of
// `mdqn train`/`mdqn config check`. The only acceptable outcomes are a config or the two
// exceptions the CLI turns into exit code 2 (ConfigError, std::invalid_argument); anything else
// escaping (std::out_of_range, YAML::Exception, filesystem_error, ...) would be exit 1 or a crash,
// so it aborts here and libFuzzer saves the input.
#include <unistd.h>

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <string>

#include "config/config_error.h"
#include "core/experiment_config.h"

namespace {
// One private folder per fuzzing process: the input file is rewritten there for every input, so
// an `include:` in the input can only name this file itself (a cycle) or files that do not exist.
const std::string& input_path() {
  static const std::string path = [] {
    char tmpl[] = "/tmp/mdqn-config-fuzz-XXXXXX";
    if (!mkdtemp(tmpl)) std::abort();
    return std::string(tmpl) + "/fuzz.yaml";
  }();
  return path;
}
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  {
    std::ofstream f(input_path(), std::ios::binary | std::ios::trunc);
    f.write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(size));
  }
  try {
    const mdqn::core::ExperimentConfig cfg = mdqn::core::load_experiment(input_path());
    // A config that loads must also survive the round trip `mdqn train` makes (config.yaml).
    (void)mdqn::core::to_yaml(cfg);
  } catch (const mdqn::config::ConfigError& e) {
    if (std::string(e.what()).find(input_path()) == std::string::npos) {
      std::fprintf(stderr, "config error without the file name: %s\n", e.what());
      std::abort();
    }
  } catch (const std::invalid_argument&) {
  } catch (const std::exception& e) {
    std::fprintf(stderr, "unexpected exception (would be exit 1, not 2): %s\n", e.what());
    std::abort();
  }
  return 0;
}
