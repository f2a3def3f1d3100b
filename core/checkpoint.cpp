#include "core/checkpoint.h"

#include <ATen/CPUGeneratorImpl.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <mutex>
#include <sstream>
#include <stdexcept>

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
constexpr const char* kWindow = "window.bin";
constexpr const char* kFiles[] = {"online.pt", "target.pt", "optimizer.pt", "replay.bin", kTorchRng, kWindow};

// Version 2 added the episode in progress (checkpoints are taken mid-episode); version 1 files were
// taken at episode boundaries and read as an empty episode.
std::string state_text(const TrainerState& s) {
  std::ostringstream os;
  os << std::setprecision(17) << "mdqn-checkpoint 2\n"
     << s.step << ' ' << s.episode << ' ' << s.updates << '\n'
     << s.smoothed_return << ' ' << s.smoothed_td << ' ' << s.have_smoothed_return << ' ' << s.have_smoothed_td << '\n'
     << s.td_sum << ' ' << s.td_count << '\n'
     << s.summary_return_sum << ' ' << s.summary_td_sum << ' ' << s.summary_episodes << ' ' << s.summary_td_episodes << '\n'
     << (std::isnan(s.last_eval_return) ? std::string("nan") : exact(s.last_eval_return)) << ' ' << s.wall_seconds << '\n'
     << s.rng << '\n'
     << s.episode_return << ' ' << s.episode_actions.size();
  for (int64_t a : s.episode_actions) os << ' ' << a;
  os << "\nend\n";
  return os.str();
}

void parse_state(const std::string& path, TrainerState& s) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error(path + ": cannot be read");
  std::string magic, eval;
  int version = 0;
  in >> magic >> version;
  if (magic != "mdqn-checkpoint" || (version != 1 && version != 2))
    throw std::runtime_error(path + ": not an mdqn checkpoint state (version 1 or 2)");
  in >> s.step >> s.episode >> s.updates >> s.smoothed_return >> s.smoothed_td >> s.have_smoothed_return >>
      s.have_smoothed_td >> s.td_sum >> s.td_count >> s.summary_return_sum >> s.summary_td_sum >> s.summary_episodes >>
      s.summary_td_episodes >> eval >> s.wall_seconds >> s.rng;
  s.episode_actions.clear();
  s.episode_return = 0;
  if (version == 2) {
    size_t n = 0;
    in >> s.episode_return >> n;
    if (in && n <= (size_t(1) << 32)) {
      s.episode_actions.resize(n);
      for (int64_t& a : s.episode_actions) in >> a;
    }
    std::string end;
    in >> end;
    if (end != "end") in.setstate(std::ios::failbit);
  }
  if (!in) throw std::runtime_error(path + ": truncated or corrupt checkpoint state");
  s.last_eval_return = eval == "nan" ? std::numeric_limits<double>::quiet_NaN() : std::stod(eval);
}

// Runs `io` on `file`; any failure is rethrown naming the file, with `advice`.
template <class F>
void on_file(const fs::path& file, const char* advice, F&& io) {
  auto fail = [&](const std::string& what) {
    throw std::runtime_error("checkpoint file " + file.string() + ": " + what +
                             (what.find(advice) == std::string::npos ? advice : ""));
  };
  try {
    io();
  } catch (const c10::Error& e) {
    fail(e.what_without_backtrace());
  } catch (const std::exception& e) {
    fail(e.what());
  }
}

constexpr const char* kWriteAdvice = " (disk full?)";
constexpr const char* kReadAdvice =
    " (the file is truncated or corrupt: remove the run's checkpoint folders, or pass --fresh, to start over)";

void write_window(const fs::path& path, const std::vector<float>& w) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  const uint64_t n = w.size();
  out.write(reinterpret_cast<const char*>(&n), sizeof n);
  out.write(reinterpret_cast<const char*>(w.data()), static_cast<std::streamsize>(n * sizeof(float)));
  out.close();
  if (!out) throw std::runtime_error("write failed");
}

std::vector<float> read_window(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  uint64_t n = 0;
  in.read(reinterpret_cast<char*>(&n), sizeof n);
  if (!in || n > (uint64_t(1) << 32)) throw std::runtime_error("truncated or corrupt");
  std::vector<float> w(static_cast<size_t>(n));
  in.read(reinterpret_cast<char*>(w.data()), static_cast<std::streamsize>(n * sizeof(float)));
  if (!in) throw std::runtime_error("truncated");
  return w;
}
}  // namespace

void write_checkpoint(const std::string& run_dir, const TrainerState& state, const CheckpointParts& parts) {
  const fs::path fresh = fs::path(run_dir) / "checkpoint.new";
  try {
    remove_tree(fresh.string());
    fs::create_directories(fresh);
    on_file(fresh / "online.pt", kWriteAdvice,
            [&] { torch::save(models::extract_member(*parts.online, parts.member), (fresh / "online.pt").string()); });
    on_file(fresh / "target.pt", kWriteAdvice,
            [&] { torch::save(models::extract_member(*parts.target, parts.member), (fresh / "target.pt").string()); });
    on_file(fresh / "optimizer.pt", kWriteAdvice, [&] {
      torch::serialize::OutputArchive archive;
      parts.optimizer->save_member(archive, parts.member);
      archive.save_to((fresh / "optimizer.pt").string());
    });
    on_file(fresh / "replay.bin", kWriteAdvice, [&] { parts.replay->save((fresh / "replay.bin").string()); });
    on_file(fresh / kTorchRng, kWriteAdvice, [&] {
      at::Generator gen = at::detail::getDefaultCPUGenerator();
      torch::Tensor rng;
      {
        std::lock_guard<std::mutex> lock(gen.mutex());
        rng = gen.get_state();
      }
      torch::save(rng, (fresh / kTorchRng).string());
    });
    on_file(fresh / kWindow, kWriteAdvice, [&] { write_window(fresh / kWindow, *parts.window); });
    // Data on disk before the renames make it the checkpoint (a power loss must not leave a renamed
    // folder of empty files); state.txt is written last: a folder without it is never used.
    for (const char* f : kFiles) on_file(fresh / f, kWriteAdvice, [&] { sync_path((fresh / f).string()); });
    on_file(fresh / "state.txt", kWriteAdvice, [&] { write_file_atomic((fresh / "state.txt").string(), state_text(state)); });
    sync_path(fresh.string());
  } catch (const std::exception& e) {
    try {
      remove_tree(fresh.string());
    } catch (...) {
    }
    throw std::runtime_error(std::string(e.what()) + "; " + run_dir +
                             "'s previous checkpoint, if any, is left as it was (checkpoint/)");
  }
}

void commit_checkpoint(const std::string& run_dir) {
  const fs::path dir = fs::path(run_dir) / "checkpoint";
  const fs::path fresh = fs::path(run_dir) / "checkpoint.new";
  const fs::path old = fs::path(run_dir) / "checkpoint.old";
  remove_tree(old.string());
  if (fs::exists(dir)) fs::rename(dir, old);
  fs::rename(fresh, dir);
  sync_path(run_dir);
}

void drop_old_checkpoint(const std::string& run_dir) { remove_tree((fs::path(run_dir) / "checkpoint.old").string()); }

std::vector<CheckpointFolder> checkpoint_folders(const std::string& run_dir) {
  std::vector<CheckpointFolder> out;
  for (const char* name : {"checkpoint", "checkpoint.new", "checkpoint.old"}) {
    const fs::path folder = fs::path(run_dir) / name;
    if (!fs::exists(folder / "state.txt")) continue;  // absent, or a write that never finished
    TrainerState s;
    parse_state((folder / "state.txt").string(), s);
    out.push_back({folder.string(), s.step});
  }
  std::stable_sort(out.begin(), out.end(), [](const auto& a, const auto& b) { return a.step > b.step; });
  return out;
}

void read_checkpoint(const std::string& folder, TrainerState& state, const CheckpointParts& parts,
                     bool restore_torch_rng) {
  const fs::path dir(folder);
  parse_state((dir / "state.txt").string(), state);
  auto load_net = [&](const char* file, models::QNetwork net) {
    on_file(dir / file, kReadAdvice, [&] {
      models::QNetwork one = models::extract_member(*net, parts.member);
      torch::load(one, (dir / file).string());
      models::copy_member(*one, 0, *net, parts.member);
    });
  };
  load_net("online.pt", parts.online);
  load_net("target.pt", parts.target);
  on_file(dir / "optimizer.pt", kReadAdvice, [&] {
    torch::serialize::InputArchive archive;
    archive.load_from((dir / "optimizer.pt").string());
    parts.optimizer->load_member(archive, parts.member);
  });
  on_file(dir / "replay.bin", kReadAdvice, [&] { parts.replay->load((dir / "replay.bin").string()); });
  if (fs::exists(dir / kWindow))  // absent in checkpoints taken at episode boundaries (version 1)
    on_file(dir / kWindow, kReadAdvice, [&] { *parts.window = read_window(dir / kWindow); });
  else
    parts.window->clear();
  if (restore_torch_rng && fs::exists(dir / kTorchRng)) {
    on_file(dir / kTorchRng, kReadAdvice, [&] {
      torch::Tensor rng_state;
      torch::load(rng_state, (dir / kTorchRng).string());
      at::Generator gen = at::detail::getDefaultCPUGenerator();
      std::lock_guard<std::mutex> lock(gen.mutex());
      gen.set_state(rng_state);
    });
  }
}

void remove_checkpoints(const std::string& run_dir) {
  for (const char* d : {"checkpoint", "checkpoint.new", "checkpoint.old"}) remove_tree((fs::path(run_dir) / d).string());
}

}  // namespace mdqn::core
