#pragma once
// Results of one `mdqn bench <what>`: named medians and side-by-side ratios, printed as a table and
// optionally written as JSON so runs can be compared across machines and commits.
#include <functional>
#include <string>
#include <vector>

namespace mdqn::experiments {

/// One measured quantity: the median over `samples` repeats (plus min/max for spread).
struct BenchRow {
  std::string name;      ///< "fused fwd+bwd (64,256,8,32)"
  double median = 0;     ///< in `unit`
  double min = 0;
  double max = 0;
  std::string unit;      ///< "ms", "GFLOP/s", "updates/s"
  int samples = 0;
};

/// A ratio between two rows measured in the same run (e.g. reference / fused).
struct BenchRatio {
  std::string name;      ///< "fused speed-up over reference"
  double value = 0;
  std::string target;    ///< "> 20x", or "" when there is none
  bool met = true;
  std::string unit = "x";  ///< printed after the value: "x" for ratios, " us" for a time against a target
};

struct BenchReport {
  std::string title;
  std::vector<std::string> notes;  ///< machine, allocator, threads...
  std::vector<BenchRow> rows;
  std::vector<BenchRatio> ratios;
};

/// Options common to every benchmark.
struct BenchOptions {
  int repeats = 0;       ///< --repeats: measured repeats per row after warm-up (0: each benchmark's own)
  bool quick = false;    ///< smaller shapes / fewer repeats, for CI smoke runs
  bool large = false;    ///< --large: also the heavy shapes (scan, population), beyond the 2-minute default
  std::string env;       ///< --env ID for env/train benchmarks ("" = each benchmark's default set)
  std::string model;     ///< --model KIND for the train benchmark ("" = every kind)
  bool vs_python = false;///< also run the Python reference in the same invocation and print ratios
  std::string device = "cpu";  ///< --device for the scan benchmark: cpu, or cuda (bench_scan_cuda.cpp)
  // `mdqn bench population` (bench_population.cpp):
  std::vector<int64_t> members;  ///< --members: population sizes P ({} = the device's default set)
  bool graph = false;            ///< --graph: CUDA-graph updates and acting (device cuda)
  int64_t steps = 0;             ///< --steps: timed env steps after learning starts (0 = default)
  int threads = 0;               ///< --threads of the population process (run.threads; 0 = every core)
  int64_t separate_max = 15;     ///< --separate-max: largest P also run as P separate processes
  int64_t seed = 0;              ///< --seed of a --child run
};

/// --repeats when given, else `fallback` (the benchmark's default).
inline int repeats_or(const BenchOptions& o, int fallback) { return o.repeats > 0 ? o.repeats : fallback; }

/// Times `fn` `repeats` times after `warmup` calls; returns a row in milliseconds.
BenchRow time_ms(const std::string& name, int repeats, int warmup, const std::function<void()>& fn);

/// Median of a sample (copies and sorts).
double median(std::vector<double> v);
/// A row from a non-empty sample: its median, min and max, and its size as the repeat count.
BenchRow summary_row(const std::string& name, const std::vector<double>& samples, const std::string& unit);
/// Milliseconds per call of n calls of fn followed by one CUDA device sync (the GPU benchmarks: the
/// host clock then covers the device work the calls queued).
double cuda_ms_per_call(int n, const std::function<void()>& fn);

void print_report(const BenchReport& r);
/// JSON: {"benchmarks": [{"title", "notes", "rows", "ratios"}...]}; written atomically.
void write_json(const std::vector<BenchReport>& reports, const std::string& path);

}  // namespace mdqn::experiments
