#include "experiments/bench/bench_report.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <sstream>
#include <stdexcept>

#include <torch/cuda.h>

#include "util/json_text.h"

namespace mdqn::experiments {

using util::json_number;
using util::json_string;

double median(std::vector<double> v) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  const size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

BenchRow time_ms(const std::string& name, int repeats, int warmup, const std::function<void()>& fn) {
  for (int i = 0; i < warmup; ++i) fn();
  std::vector<double> ms;
  ms.reserve(static_cast<size_t>(repeats));
  for (int i = 0; i < repeats; ++i) {
    const auto t0 = std::chrono::steady_clock::now();
    fn();
    ms.push_back(std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count());
  }
  return summary_row(name, ms, "ms");
}

double cuda_ms_per_call(int n, const std::function<void()>& fn) {
  const auto t0 = std::chrono::steady_clock::now();
  for (int i = 0; i < n; ++i) fn();
  torch::cuda::synchronize();
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count() / n;
}

BenchRow summary_row(const std::string& name, const std::vector<double>& samples, const std::string& unit) {
  return {name, median(samples), *std::min_element(samples.begin(), samples.end()),
          *std::max_element(samples.begin(), samples.end()), unit, static_cast<int>(samples.size())};
}

void print_report(const BenchReport& r) {
  std::cout << "\n== " << r.title << " ==\n";
  for (const auto& n : r.notes) std::cout << "  " << n << "\n";
  size_t w = 4;
  for (const auto& row : r.rows) w = std::max(w, row.name.size());
  for (const auto& q : r.ratios) w = std::max(w, q.name.size());
  std::cout << "  " << std::left << std::setw(static_cast<int>(w)) << "name" << "  " << std::right << std::setw(12)
            << "median" << std::setw(12) << "min" << std::setw(12) << "max" << "  unit (n)\n";
  for (const auto& row : r.rows) {
    std::cout << "  " << std::left << std::setw(static_cast<int>(w)) << row.name << "  " << std::right << std::setw(12)
              << std::setprecision(4) << std::fixed << row.median << std::setw(12) << row.min << std::setw(12)
              << row.max << "  " << row.unit << " (" << row.samples << ")\n";
  }
  for (const auto& q : r.ratios) {
    std::cout << "  " << std::left << std::setw(static_cast<int>(w)) << q.name << "  " << std::right << std::setw(12)
              // Three decimals below 10, so 1.103 against "<= 1.1" does not print as 1.10.
              << std::setprecision(std::abs(q.value) < 10 ? 3 : 2) << q.value << q.unit;
    if (!q.target.empty()) std::cout << "   target " << q.target << (q.met ? "  [met]" : "  [NOT met]");
    std::cout << "\n";
  }
  std::cout.unsetf(std::ios::fixed);
}

namespace {
// Ten significant digits: timings are not more precise than that.
std::string num(double v) { return json_number(v, 10); }
}  // namespace

void write_json(const std::vector<BenchReport>& reports, const std::string& path) {
  std::ostringstream os;
  os << "{\"benchmarks\": [";
  for (size_t i = 0; i < reports.size(); ++i) {
    const auto& r = reports[i];
    os << (i ? ",\n " : "\n ") << "{\"title\": " << json_string(r.title) << ", \"notes\": [";
    for (size_t j = 0; j < r.notes.size(); ++j) os << (j ? ", " : "") << json_string(r.notes[j]);
    os << "], \"rows\": [";
    for (size_t j = 0; j < r.rows.size(); ++j) {
      const auto& row = r.rows[j];
      os << (j ? ", " : "") << "{\"name\": " << json_string(row.name) << ", \"median\": " << num(row.median)
         << ", \"min\": " << num(row.min) << ", \"max\": " << num(row.max) << ", \"unit\": " << json_string(row.unit)
         << ", \"samples\": " << row.samples << "}";
    }
    os << "], \"ratios\": [";
    for (size_t j = 0; j < r.ratios.size(); ++j) {
      const auto& q = r.ratios[j];
      os << (j ? ", " : "") << "{\"name\": " << json_string(q.name) << ", \"value\": " << num(q.value)
         << ", \"unit\": " << json_string(q.unit) << ", \"target\": " << json_string(q.target)
         << ", \"met\": " << (q.met ? "true" : "false") << "}";
    }
    os << "]}";
  }
  os << "\n]}\n";
  const std::string tmp = path + ".tmp";
  {
    std::ofstream f(tmp, std::ios::trunc);
    if (!f) throw std::runtime_error("cannot write " + tmp);
    f << os.str();
    if (!f) throw std::runtime_error("error writing " + tmp);
  }
  std::filesystem::rename(tmp, path);
}

}  // namespace mdqn::experiments
