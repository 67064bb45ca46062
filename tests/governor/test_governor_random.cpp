// (v) Random infeasible target sequences on 8 agents: targets anywhere, inside walls and inside
// each other, changed every 0.8 s. Zero violations for every DSM type and both protocols, without
// and with the model-gap cover (whose position margin also moves the field's wall layers,
// docs/robustness.md §5.1).
#include "tests/governor/sim_helpers.h"

#include <gtest/gtest.h>

using namespace derg;
using namespace derg::governor;
using namespace derg::govtest;

namespace {

constexpr int kSequences = 50;     // per DSM type and protocol
constexpr int kTargetsPerSeq = 3;  // target changes per sequence
constexpr double kHold = 0.8;      // seconds per target set

double u(std::uint64_t seed, std::uint64_t& k) { return u01(hash_u64(seed, 0x7261ull, k++)); }

// Eight hovering start positions, pairwise ≥ 0.8 m apart, 0.3 m inside the room.
std::vector<Vec3> random_starts(std::uint64_t seed) {
  std::vector<Vec3> p;
  std::uint64_t k = 0;
  while (p.size() < 8) {
    const Vec3 c(-1.7 + 3.4 * u(seed, k), -1.7 + 3.4 * u(seed, k), 0.4 + 1.7 * u(seed, k));
    bool ok = true;
    for (const Vec3& q : p) ok &= (q - c).norm() >= 0.8;
    if (ok) p.push_back(c);
  }
  return p;
}

// Targets anywhere in the room grown by 0.6 m (inside walls, floor, ceiling); a third of the
// agents share another agent's target (inside each other).
std::vector<Vec3> random_targets(std::uint64_t seed, std::uint64_t& k) {
  std::vector<Vec3> t(8);
  for (Vec3& r : t) r = Vec3(-2.6 + 5.2 * u(seed, k), -2.6 + 5.2 * u(seed, k), -0.6 + 3.7 * u(seed, k));
  for (int i = 1; i < 8; ++i)
    if (u(seed, k) < 0.33) t[i] = t[static_cast<int>(u(seed, k) * i)];
  return t;
}

void run_sequences(DsmType d, Protocol p, bool cover = false) {
  std::uint64_t total = 0;
  double min_sep = 1e9, min_clear = 1e9;
  for (int seq = 0; seq < kSequences; ++seq) {
    const std::uint64_t seed = 1000 + seq;
    sim::SimConfig c = base_config(d, p, random_starts(seed));
    c.seed = seed;
    c.governor.model_margin_auto = cover;
    sim::Simulation s(c);
    Metrics m;
    std::uint64_t k = 100;
    for (int j = 0; j < kTargetsPerSeq; ++j) {
      const std::vector<Vec3> t = random_targets(seed, k);
      for (int i = 0; i < 8; ++i) s.set_target(i, t[i]);
      run(s, s.time() + kHold, m);
    }
    if (m.violations) {
      std::printf("  sequence %d (seed %llu): %llu violations, min separation %.3f, min clearance %.3f\n", seq,
                  static_cast<unsigned long long>(seed), static_cast<unsigned long long>(m.violations), m.min_sep,
                  m.min_clear);
    }
    total += m.violations;
    min_sep = std::min(min_sep, m.min_sep);
    min_clear = std::min(min_clear, m.min_clear);
  }
  std::printf("(v) %s/%s%s: %d sequences, violations %llu, min separation %s, min clearance %.3f m\n",
              kDsmTypeNames[static_cast<int>(d)], kProtocolNames[static_cast<int>(p)], cover ? ", cover on" : "",
              kSequences, static_cast<unsigned long long>(total), sep_text(min_sep).c_str(), min_clear);
  EXPECT_EQ(total, 0u);
  EXPECT_GE(min_sep, 0.2);
  EXPECT_GE(min_clear, 0.0);
}

}  // namespace

TEST(RandomInfeasible, LyapunovSpheres) { run_sequences(DsmType::Lyapunov, Protocol::Spheres); }
TEST(RandomInfeasible, LyapunovTubes) { run_sequences(DsmType::Lyapunov, Protocol::Tubes); }
TEST(RandomInfeasible, OptimalSpheres) { run_sequences(DsmType::OptimalLyapunov, Protocol::Spheres); }
TEST(RandomInfeasible, OptimalTubes) { run_sequences(DsmType::OptimalLyapunov, Protocol::Tubes); }
TEST(RandomInfeasible, TrajectorySpheres) { run_sequences(DsmType::Trajectory, Protocol::Spheres); }
TEST(RandomInfeasible, TrajectoryTubes) { run_sequences(DsmType::Trajectory, Protocol::Tubes); }
TEST(RandomInfeasible, InvarianceSpheres) { run_sequences(DsmType::Invariance, Protocol::Spheres); }
TEST(RandomInfeasible, InvarianceTubes) { run_sequences(DsmType::Invariance, Protocol::Tubes); }

TEST(RandomInfeasibleWithTheCover, LyapunovSpheres) { run_sequences(DsmType::Lyapunov, Protocol::Spheres, true); }
TEST(RandomInfeasibleWithTheCover, LyapunovTubes) { run_sequences(DsmType::Lyapunov, Protocol::Tubes, true); }
TEST(RandomInfeasibleWithTheCover, OptimalSpheres) { run_sequences(DsmType::OptimalLyapunov, Protocol::Spheres, true); }
TEST(RandomInfeasibleWithTheCover, OptimalTubes) { run_sequences(DsmType::OptimalLyapunov, Protocol::Tubes, true); }
TEST(RandomInfeasibleWithTheCover, TrajectorySpheres) { run_sequences(DsmType::Trajectory, Protocol::Spheres, true); }
TEST(RandomInfeasibleWithTheCover, TrajectoryTubes) { run_sequences(DsmType::Trajectory, Protocol::Tubes, true); }
TEST(RandomInfeasibleWithTheCover, InvarianceSpheres) { run_sequences(DsmType::Invariance, Protocol::Spheres, true); }
TEST(RandomInfeasibleWithTheCover, InvarianceTubes) { run_sequences(DsmType::Invariance, Protocol::Tubes, true); }
