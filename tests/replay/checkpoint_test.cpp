#include <cstdio>
#include <fstream>
#include <vector>

#include "tests/support/catch_torch.h"

#include "replay/replay_buffer.h"
#include "tests/support/temp_dir.h"

using namespace mdqn::replay;

namespace {

// Feeds `steps` transitions of a deterministic stream starting at step `from` (episodes of 13).
void feed(ReplayBuffer& b, int64_t from, int64_t steps) {
  for (int64_t i = from; i < from + steps; ++i) {
    if (i % 13 == 0) b.begin_episode({float(i), 0.5f});
    b.add(i % 4, double(i % 7) - 3.0, {float(i) + 0.25f, float(i % 5)}, i % 13 == 12 && i % 2 == 0,
          i % 13 == 12 && i % 2 == 1);
  }
}

void require_equal(const Batch& a, const Batch& b) {
  REQUIRE(a.indices == b.indices);
  REQUIRE(torch::equal(a.obs, b.obs));
  REQUIRE(torch::equal(a.next_obs, b.next_obs));
  REQUIRE(torch::equal(a.actions, b.actions));
  REQUIRE(torch::equal(a.rewards, b.rewards));
  REQUIRE(torch::equal(a.bootstrap, b.bootstrap));
  REQUIRE(torch::equal(a.weights, b.weights));
}

std::vector<double> td_of(const Batch& batch) {
  std::vector<double> td;
  for (int64_t i : batch.indices) td.push_back(0.01 * double((i * 37) % 101));
  return td;
}

}  // namespace

TEST_CASE("ReplayBuffer: save/restore gives identical future samples", "[replay][checkpoint]") {
  for (const char* sampler : {"prioritized", "uniform"}) {
    DYNAMIC_SECTION(sampler) {
      mdqn::testing::TempDir dir;
      ReplayConfig cfg;
      cfg.capacity = 60;
      cfg.sampler = sampler;
      cfg.n_step = 3;
      cfg.weight_norm = "global_max";
      ReplayBuffer a(cfg, {2}, 4, 0.9, 5);
      feed(a, 0, 150);  // wrapped, and saved mid-episode
      for (int k = 0; k < 5; ++k) {
        const Batch s = a.sample(16, 0.5);
        a.update_priorities(s.indices, td_of(s));
      }
      const std::string path = (dir.path() / "replay.bin").string();
      a.save(path);
      ReplayBuffer b(cfg, {2}, 4, 0.9, 999);  // another seed: the RNG state must come from the file
      b.load(path);
      CHECK(b.size() == a.size());
      CHECK(b.stored() == a.stored());
      for (int k = 0; k < 20; ++k) {
        const Batch sa = a.sample(16, 0.6), sb = b.sample(16, 0.6);
        require_equal(sa, sb);
        a.update_priorities(sa.indices, td_of(sa));
        b.update_priorities(sb.indices, td_of(sb));
        feed(a, 150 + k * 3, 3);
        feed(b, 150 + k * 3, 3);
      }
    }
  }
}

TEST_CASE("ReplayBuffer: load refuses checkpoints of another configuration or corrupt files",
          "[replay][checkpoint][errors]") {
  mdqn::testing::TempDir dir;
  ReplayConfig cfg;
  cfg.capacity = 30;
  ReplayBuffer a(cfg, {2}, 4, 0.9, 5);
  feed(a, 0, 40);
  const std::string path = (dir.path() / "replay.bin").string();
  a.save(path);

  ReplayConfig other = cfg;
  other.capacity = 31;
  ReplayBuffer b(other, {2}, 4, 0.9, 5);
  CHECK_THROWS_WITH(b.load(path), Catch::Contains("capacity=30") && Catch::Contains("capacity=31"));
  ReplayBuffer c(cfg, {2}, 5, 0.9, 5);
  CHECK_THROWS_WITH(c.load(path), Catch::Contains("sequence_length=4"));

  std::ifstream in(path, std::ios::binary);
  std::vector<char> bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const std::string cut = dir.write("cut.bin", std::string(bytes.begin(), bytes.begin() + long(bytes.size() / 2)));
  ReplayBuffer d(cfg, {2}, 4, 0.9, 5);
  CHECK_THROWS_WITH(d.load(cut), Catch::Contains("truncated"));
  CHECK_THROWS_WITH(d.load(dir.write("junk.bin", "not a checkpoint")), Catch::Contains("not a replay checkpoint"));
  // A checkpoint of the previous layout (format 1) is refused by name, never read as garbage.
  std::string old_format(bytes.begin(), bytes.end());
  old_format[7] = '1';
  CHECK_THROWS_WITH(d.load(dir.write("v1.bin", old_format)), Catch::Contains("format 1") && Catch::Contains("format 2"));
  CHECK_THROWS_WITH(d.load((dir.path() / "missing.bin").string()), Catch::Contains("cannot open"));
}
