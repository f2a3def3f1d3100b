// libFuzzer harness: arbitrary bytes as a run's summary.json -> read_run_record, what `mdqn table`
// does with every run of a sweep. A broken file must end in std::runtime_error (JsonError is one)
// naming the file; std::logic_error (a typed access on the wrong JSON type) or anything else
// escaping is a bug in the reader.
#include <unistd.h>

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <string>

#include "experiments/tables/json_value.h"
#include "experiments/tables/run_record.h"

namespace {
const std::string& input_path() {
  static const std::string path = [] {
    char tmpl[] = "/tmp/mdqn-summary-fuzz-XXXXXX";
    if (!mkdtemp(tmpl)) std::abort();
    return std::string(tmpl) + "/summary.json";
  }();
  return path;
}
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  try {
    (void)mdqn::experiments::parse_json(text, "fuzz");
  } catch (const mdqn::experiments::JsonError&) {
  }
  {
    std::ofstream f(input_path(), std::ios::binary | std::ios::trunc);
    f << text;
  }
  try {
    (void)mdqn::experiments::read_run_record(input_path());
  } catch (const std::logic_error& e) {
    std::fprintf(stderr, "logic_error escaped the reader: %s\n", e.what());
    std::abort();
  } catch (const std::runtime_error& e) {
    if (std::string(e.what()).find(input_path()) == std::string::npos) {
      std::fprintf(stderr, "error without the file name: %s\n", e.what());
      std::abort();
    }
  }
  return 0;
}
