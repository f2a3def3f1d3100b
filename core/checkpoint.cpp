#include "core/checkpoint.h"

#include <filesystem>
#include <fstream>
#include <iomanip>
#include <mutex>
#include <sstream>
#include <stdexcept>

#include <ATen/CPUGeneratorImpl.h>

#include "core/file_tree.h"
#include "core/run_files.h"

namespace mdqn::core {

namespace fs = std::filesystem;

namespace {
// Round-trips a double through text (std::to_string keeps only 6 decimals).
std::string exact(double v) {
  std::ostringstream os;
  os << std::setprecision(17) << v;
  return os.str();
}

// The global CPU generator feeds dropout (transformer.dropout > 0); without its state a resumed run
// would draw other dropout masks than the uninterrupted one.
constexpr const char* kTorchRng = "torch_rng.pt";

std::string state_text(const TrainerState& s) {
  std::ostringstream os;
  os << std::setprecision(17) << "mdqn-checkpoint 1\n"
     << s.step << ' ' << s.episode << ' ' << s.updates << '\n'
     << s.smoothed_return << ' ' << s.smoothed_td << ' ' << s.have_smoothed_return << ' ' << s.have_smoothed_td << '\n'
     << s.td_sum << ' ' << s.td_count << '\n'
     << s.summary_return_sum << ' ' << s.summary_td_sum << ' ' << s.summary_episodes << ' ' << s.summary_td_episodes << '\n'
     << (std::isnan(s.last_eval_return) ? std::string("nan") : exact(s.last_eval_return)) << ' ' << s.wall_seconds << '\n'
     << s.rng << '\n';
  return os.str();
}

void parse_state(const std::string& path, TrainerState& s) {
  std::ifstream in(path);
  std::string magic, eval;
  int version = 0;
  in >> magic >> version;
  if (magic != "mdqn-checkpoint" || version != 1) throw std::runtime_error(path + ": not an mdqn checkpoint (version 1)");
  in >> s.step >> s.episode >> s.updates >> s.smoothed_return >> s.smoothed_td >> s.have_smoothed_return >>
      s.have_smoothed_td >> s.td_sum >> s.td_count >> s.summary_return_sum >> s.summary_td_sum >> s.summary_episodes >>
      s.summary_td_episodes >> eval >> s.wall_seconds >> s.rng;
  if (!in) throw std::runtime_error(path + ": truncated or corrupt checkpoint state");
  s.last_eval_return = eval == "nan" ? std::numeric_limits<double>::quiet_NaN() : std::stod(eval);
}
}  // namespace

void save_checkpoint(const std::string& run_dir, const TrainerState& state, models::QNetwork& online,
                     models::QNetwork& target, torch::optim::Optimizer& optimizer, const replay::ReplayBuffer& replay) {
  const fs::path dir = fs::path(run_dir) / "checkpoint";
  const fs::path fresh = fs::path(run_dir) / "checkpoint.new";
  const fs::path old = fs::path(run_dir) / "checkpoint.old";
  remove_tree(fresh.string());
  fs::create_directories(fresh);
  torch::save(online, (fresh / "online.pt").string());
  torch::save(target, (fresh / "target.pt").string());
  torch::save(optimizer, (fresh / "optimizer.pt").string());
  replay.save((fresh / "replay.bin").string());
  {
    at::Generator gen = at::detail::getDefaultCPUGenerator();
    std::lock_guard<std::mutex> lock(gen.mutex());
    torch::save(gen.get_state(), (fresh / kTorchRng).string());
  }
  // Data on disk before the renames make it the checkpoint (a power loss must not leave a renamed
  // folder of empty files); state.txt is written last: a folder without it is never used.
  for (const char* f : {"online.pt", "target.pt", "optimizer.pt", "replay.bin", kTorchRng}) sync_path((fresh / f).string());
  write_file_atomic((fresh / "state.txt").string(), state_text(state));
  sync_path(fresh.string());
  remove_tree(old.string());
  if (fs::exists(dir)) fs::rename(dir, old);
  fs::rename(fresh, dir);
  remove_tree(old.string());
  sync_path(run_dir);
}

void remove_checkpoints(const std::string& run_dir) {
  for (const char* d : {"checkpoint", "checkpoint.new", "checkpoint.old"}) remove_tree((fs::path(run_dir) / d).string());
}

bool load_checkpoint(const std::string& run_dir, TrainerState& state, models::QNetwork& online,
                     models::QNetwork& target, torch::optim::Optimizer& optimizer, replay::ReplayBuffer& replay) {
  fs::path dir = fs::path(run_dir) / "checkpoint";
  // A kill between the two renames of save_checkpoint leaves only checkpoint.old (complete).
  if (!fs::exists(dir / "state.txt")) dir = fs::path(run_dir) / "checkpoint.old";
  if (!fs::exists(dir / "state.txt")) return false;
  parse_state((dir / "state.txt").string(), state);
  torch::load(online, (dir / "online.pt").string());
  torch::load(target, (dir / "target.pt").string());
  torch::load(optimizer, (dir / "optimizer.pt").string());
  replay.load((dir / "replay.bin").string());
  if (fs::exists(dir / kTorchRng)) {  // absent in checkpoints written before it was saved
    torch::Tensor rng_state;
    torch::load(rng_state, (dir / kTorchRng).string());
    at::Generator gen = at::detail::getDefaultCPUGenerator();
    std::lock_guard<std::mutex> lock(gen.mutex());
    gen.set_state(rng_state);
  }
  return true;
}

}  // namespace mdqn::core
