// The priority-based distributed MPC baseline (docs/theory.md §8.2): one MpcTracker per drone,
// each drone's predicted trajectory broadcast at a lower rate, priority = index (0 highest), and
// two heuristics on the conflicts found along the horizon against the others' last broadcasts:
//   altitude yield: a conflict with a higher-priority drone within climb_steps raises this
//     drone's commanded altitude to that drone's predicted altitude + climb_correction; with no
//     conflict left the raised altitude decays at altitude_decay;
//   speed scaling: the first conflict with the radius inflated by scaling_inflation (any
//     priority) scales the horizontal bound on the set-point rate from 1 (at scale_start_steps)
//     down to scale_min (at scale_end_steps and nearer).
// A conflict at horizon step k: horizontal distance < conflict_radius and |Δz| <
// altitude_threshold. Heuristic: nothing here guarantees separation.
//
// The drones' solves in one step are independent (each reads only the last broadcasts), so they
// run in parallel and the result does not depend on the thread count.
#pragma once

#include "core/baselines/mpc_tracker.h"
#include "core/common/error.h"
#include "core/common/types.h"
#include "core/model/quadrotor.h"

#include <cstdint>
#include <memory>
#include <vector>

namespace derg::baselines {

struct DmpcConfig {
  MpcConfig mpc;
  double solve_rate = 20.0;               // MPC solves per second (each drone), Hz; valid [1/mpc.dt, 500]
  double broadcast_rate = 5.0;            // trajectory broadcasts per second, Hz; valid (0, solve_rate]
  double conflict_radius = 0.5;           // horizontal conflict distance, m (CTU-MRS: 3.0 m, scaled by 1/6)
  double altitude_threshold = 2.9 / 6.0;  // |Δz| below which drones conflict, m (CTU-MRS: 2.9 m)
  double climb_correction = 0.5;          // climb above the higher-priority drone, m (CTU-MRS: 3.0 m)
  double scaling_inflation = 1.0 / 6.0;   // radius inflation of the speed-scaling check, m (CTU-MRS: 1.0 m)
  int climb_steps = 25;                   // horizon steps within which a conflict makes a drone climb
  int scale_start_steps = 25;             // speed scaling starts at a conflict this many steps ahead
  int scale_end_steps = 10;               // ... and reaches scale_min at this many steps or fewer
  double scale_min = 0.25;                // smallest horizontal speed factor; valid (0, 1]
  double altitude_decay = 2.0 / 6.0;      // decay of the raised altitude, m/s (CTU-MRS: 2 cm per 10 ms)
  // No error when valid, else a message naming the fields ("dmpc.…", "mpc.…").
  Error validate() const;
};

// One drone's trajectory broadcast: positions p_0 … p_H at t0 + k·dt.
struct TrajectoryMsg {
  double t0 = -1.0;  // < 0: nothing sent yet
  std::vector<Vec3> p;
  // The position at time t: linear between samples, held before the first and after the last.
  Vec3 at(double t, double dt) const;
};

struct DmpcAgentInfo {
  double z_raised = -1e9;    // raised altitude of the altitude yield (−1e9: none), m
  double speed_scale = 1.0;  // horizontal speed factor of the last solve
  bool yielding = false;     // the last solve found a conflict with a higher-priority drone
  int first_conflict = -1;   // horizon step of the first (inflated) conflict at the last solve, −1 none
  std::uint64_t yields = 0;  // solves with a yield
  double solve_seconds = 0;  // wall time in this drone's conflict checks and QPs, summed, s
};

class PriorityDmpc {
 public:
  // The baseline for n drones, or null with `err` naming the bad field.
  static std::unique_ptr<PriorityDmpc> create(const DmpcConfig& cfg, int n, Error& err);
  // Every tracker at rest at its drone's position; nothing broadcast yet. t: the current time.
  void reset(const std::vector<model::QuadState>& x, double t);
  // One control step of length Ts at time t: at the solve instants every drone checks conflicts
  // and solves its QPs (from its state x[i], towards goals[i]); at the broadcast instants the
  // plans are sent (received at once: an ideal channel). Returns each drone's set-point for
  // this step in refs (the reference the Lee controller tracks).
  void step(double t, double Ts, const std::vector<model::QuadState>& x, const std::vector<Vec3>& goals,
            std::vector<Vec3>& refs);
  int num_agents() const { return static_cast<int>(trk_.size()); }
  const DmpcConfig& config() const { return cfg_; }
  const MpcTracker& tracker(int i) const { return *trk_[static_cast<std::size_t>(i)]; }
  const DmpcAgentInfo& info(int i) const { return info_[static_cast<std::size_t>(i)]; }
  const TrajectoryMsg& broadcast(int i) const { return sent_[static_cast<std::size_t>(i)]; }
  // Sums over the drones.
  MpcStats stats() const;
  std::uint64_t solves() const { return solves_; }  // solve instants so far (each: every drone)

 private:
  explicit PriorityDmpc(const DmpcConfig& cfg);
  // Conflict check and QPs of drone i at time t.
  void solve_one(int i, double t, const model::QuadState& x, const Vec3& goal);
  DmpcConfig cfg_;
  std::vector<std::unique_ptr<MpcTracker>> trk_;
  std::vector<TrajectoryMsg> sent_;  // last broadcast of each drone
  std::vector<DmpcAgentInfo> info_;
  std::vector<double> plan_t0_;  // time of each drone's last solve
  double next_solve_ = 0, next_broadcast_ = 0;
  std::uint64_t solves_ = 0;
};

}  // namespace derg::baselines
