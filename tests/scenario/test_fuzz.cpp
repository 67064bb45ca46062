// Seeded mutation test of the loader: thousands of corrupted versions of the shipped scenarios
// (characters flipped, deleted, inserted; values swapped; keys duplicated; numbers replaced by
// nan, inf, huge or negative values) must each load or be rejected with a positioned message,
// quickly, without crashing. A mutated scenario that loads must also build a Simulation.
#include "core/scenario/loader.h"
#include "core/sim/simulation.h"

#include "test_util.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <random>
#include <regex>

namespace derg::scenario {
namespace {

struct Source {
  std::string name, dir, text;
};

std::vector<Source> sources() {
  std::vector<Source> out;
  for (const std::string& folder :
       {std::string(DERG_SOURCE_DIR) + "/assets/scenarios", std::string(DERG_TEST_DATA) + "/scenarios"}) {
    std::vector<std::filesystem::path> files;
    for (const auto& e : std::filesystem::directory_iterator(folder))
      if (e.path().extension() == ".yaml") files.push_back(e.path());
    std::sort(files.begin(), files.end());
    for (const auto& p : files) out.push_back({p.filename().string(), folder, test::read_file(p.string())});
  }
  return out;
}

const char* kWeird[] = {"nan",        ".nan",     "-.inf",  ".inf", "inf",        "1e308",  "1e999",
                        "-1e9",       "1e9",      "0",      "-0",   "4294967296", "1e-320", "99999999999999999999",
                        "-1",         "0x10",     "true",   "~",    "[]",         "{}",     "\"1\"",
                        "1000000000", "10000000", "-3600.5"};
const char kChars[] = ":-[]{},#&*!|>'\"%@` \n\t0123456789.eE+abcxyz";

std::string mutate(std::string s, std::mt19937_64& rng) {
  auto pick = [&](std::size_t n) { return static_cast<std::size_t>(rng() % std::max<std::size_t>(n, 1)); };
  static const std::regex num(R"([-+]?[0-9]*\.?[0-9]+([eE][-+]?[0-9]+)?)");
  const int kind = static_cast<int>(rng() % 7);
  switch (kind) {
    case 0: {  // flip characters
      for (int k = 0, n = 1 + static_cast<int>(rng() % 3); k < n && !s.empty(); ++k)
        s[pick(s.size())] = kChars[pick(sizeof kChars - 1)];
      break;
    }
    case 1: {  // delete a run
      if (s.empty()) break;
      const std::size_t at = pick(s.size());
      s.erase(at, 1 + pick(12));
      break;
    }
    case 2: {  // insert characters
      const std::size_t at = pick(s.size() + 1);
      std::string ins;
      for (int k = 0, n = 1 + static_cast<int>(rng() % 6); k < n; ++k) ins += kChars[pick(sizeof kChars - 1)];
      s.insert(at, ins);
      break;
    }
    case 3:    // replace a number by something hostile
    case 4: {  // swap two numbers
      std::vector<std::pair<std::size_t, std::size_t>> spans;
      for (auto it = std::sregex_iterator(s.begin(), s.end(), num); it != std::sregex_iterator(); ++it)
        spans.emplace_back(static_cast<std::size_t>(it->position()), static_cast<std::size_t>(it->length()));
      if (spans.empty()) break;
      if (kind == 3) {
        const auto [p, l] = spans[pick(spans.size())];
        s.replace(p, l, kWeird[pick(std::size(kWeird))]);
      } else {
        auto a = spans[pick(spans.size())], b = spans[pick(spans.size())];
        if (a.first > b.first) std::swap(a, b);
        if (a.first + a.second > b.first) break;
        const std::string va = s.substr(a.first, a.second), vb = s.substr(b.first, b.second);
        s.replace(b.first, b.second, va);
        s.replace(a.first, a.second, vb);
      }
      break;
    }
    case 5: {  // duplicate a line (duplicate keys, duplicate agents)
      std::vector<std::size_t> starts{0};
      for (std::size_t i = 0; i < s.size(); ++i)
        if (s[i] == '\n') starts.push_back(i + 1);
      const std::size_t a = starts[pick(starts.size())];
      const std::size_t e = s.find('\n', a);
      const std::string line = s.substr(a, e == std::string::npos ? std::string::npos : e - a + 1);
      s.insert(a, line);
      break;
    }
    default: {  // truncate
      s.resize(pick(s.size() + 1));
      break;
    }
  }
  return s;
}

TEST(ScenarioFuzz, MutatedScenariosNeverCrashOrHang) {
  const std::vector<Source> src = sources();
  ASSERT_GE(src.size(), 7u);
  std::mt19937_64 rng(0xD3E6'2026ull);
  const int per_file = 250;
  int accepted = 0, rejected = 0;
  double worst = 0.0;
  const auto t_all = std::chrono::steady_clock::now();
  for (const Source& s : src) {
    // Large files get fewer mutations so the whole test stays in a few seconds.
    const int n = s.text.size() > 20000 ? per_file / 10 : per_file;
    for (int i = 0; i < n; ++i) {
      std::string text = s.text;
      for (int m = 0, k = 1 + static_cast<int>(rng() % 3); m < k; ++m) text = mutate(std::move(text), rng);
      SCOPED_TRACE(s.name + " mutation " + std::to_string(i));
      Error err;
      const auto t0 = std::chrono::steady_clock::now();
      const Scenario sc = load_scenario_from_string(text, s.name, err, s.dir);
      const double dt = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      worst = std::max(worst, dt);
      ASSERT_LT(dt, 5.0) << "loader took " << dt << " s";
      if (!err.ok()) {
        ++rejected;
        EXPECT_FALSE(err.message.empty());
        EXPECT_FALSE(err.file.empty());
        EXPECT_GE(err.line, 0);
        continue;
      }
      ++accepted;
      ASSERT_FALSE(sc.sim.agents.empty());
      ASSERT_LE(sc.sim.agents.size(), static_cast<std::size_t>(kMaxAgents));
      ASSERT_GT(sc.duration, 0.0);
      ASSERT_LE(sc.duration, kMaxDuration);
      ASSERT_TRUE(sc.sim.validate().ok()) << sc.sim.validate().message;
      for (const TargetCommand& c : sc.script) {
        ASSERT_TRUE(std::isfinite(c.t) && c.r.allFinite());
        ASSERT_GE(c.agent, 0);
        ASSERT_LT(c.agent, static_cast<int>(sc.sim.agents.size()));
      }
      // Whatever the loader accepts, the simulation accepts and can step.
      if (sc.sim.agents.size() <= 40 && (accepted % 10) == 0) {
        EXPECT_NO_THROW({
          sim::Simulation sim(sc.sim);
          for (int k = 0; k < 3; ++k) sim.step();
        });
      }
    }
  }
  const double total = std::chrono::duration<double>(std::chrono::steady_clock::now() - t_all).count();
  std::printf("fuzz: %d accepted, %d rejected, slowest load %.3f s, total %.2f s\n", accepted, rejected, worst, total);
  EXPECT_GT(rejected, accepted / 4);  // the mutations do hit the validation
  EXPECT_GT(accepted, 0);             // and some harmless ones load
}

}  // namespace
}  // namespace derg::scenario
