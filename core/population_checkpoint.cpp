#include "core/population_checkpoint.h"

#include <map>
#include <stdexcept>

namespace mdqn::core {

void save_population_checkpoint(const std::vector<std::string>& run_dirs, const std::vector<const TrainerState*>& states,
                                const std::vector<CheckpointParts>& parts) {
  for (size_t m = 0; m < run_dirs.size(); ++m) write_checkpoint(run_dirs[m], *states[m], parts[m]);
  for (const std::string& dir : run_dirs) commit_checkpoint(dir);
  for (const std::string& dir : run_dirs) drop_old_checkpoint(dir);
}

std::vector<std::string> common_checkpoint(const std::vector<std::string>& run_dirs, int64_t* step) {
  std::vector<std::vector<CheckpointFolder>> folders;
  size_t with = 0;
  for (const std::string& dir : run_dirs) {
    folders.push_back(checkpoint_folders(dir));
    with += folders.back().empty() ? 0 : 1;
  }
  if (with == 0) return {};
  auto describe = [&] {
    std::string s;
    for (size_t m = 0; m < run_dirs.size(); ++m)
      s += "\n  " + run_dirs[m] + ": " +
           (folders[m].empty() ? std::string("no checkpoint") : "checkpoint at step " + std::to_string(folders[m][0].step));
    return s;
  };
  if (with < run_dirs.size())
    throw std::invalid_argument("these runs cannot resume in one population (some have a checkpoint, some none):" +
                                describe());
  // Steps every run has, newest first.
  std::map<int64_t, size_t> count;
  for (const auto& f : folders) {
    std::map<int64_t, bool> seen;
    for (const auto& c : f) seen[c.step] = true;
    for (const auto& [s, _] : seen) ++count[s];
  }
  for (auto it = count.rbegin(); it != count.rend(); ++it) {
    if (it->second != run_dirs.size()) continue;
    *step = it->first;
    std::vector<std::string> out;
    for (const auto& f : folders)
      for (const auto& c : f)
        if (c.step == it->first) {
          out.push_back(c.path);
          break;
        }
    return out;
  }
  throw std::invalid_argument("these runs share no checkpoint step and cannot resume in one population:" + describe());
}

}  // namespace mdqn::core
