// One flight of a workload by a D-ERG variant or by the D-MPC baseline, with the same full
// Crazyflie dynamics and Lee controller and the same metrics (docs/theory.md §8.3): the
// comparison behind `derg bench --compare dmpc`. The D-MPC drives the simulation in direct mode:
// each step its set-points become the applied references that the Lee controller tracks.
#pragma once

#include "core/baselines/dmpc.h"
#include "core/common/error.h"
#include "core/scenario/swap_workload.h"
#include "core/sim/simulation.h"

#include <array>
#include <cstdint>
#include <functional>
#include <string>

namespace derg::baselines {

enum class Method : std::uint8_t { DergLyapunovTubes, DergLyapunovSpheres, DergTrajectoryTubes, Dmpc };
inline constexpr std::array<const char*, 4> kMethodNames{"derg-lyap-tubes", "derg-lyap-spheres", "derg-traj-tubes",
                                                         "dmpc"};

struct FlightOptions {
  double duration = 60.0;   // simulated seconds at most, s
  double arrive_tol = 0.1;  // an agent has arrived within this distance of its goal, m
  int threads = 2;          // OpenMP threads
  double ws_margin = 0.1;   // D-MPC workspace: the room minus R + this margin, m
  DmpcConfig dmpc;          // D-MPC settings (workspace, gains and speed bounds are set per flight)
};

struct FlightResult {
  std::string method;
  int agents = 0;
  double makespan = -1.0;        // first time every agent is within arrive_tol of its goal, s (< 0: never)
  double arrived = 0.0;          // fraction of agents within arrive_tol at the end
  double sim_time = 0.0;         // simulated time flown, s
  std::uint64_t violations = 0;  // Simulation::violation_count(): pairs closer than 2R and wall contacts
  double min_separation = 1e9;   // smallest centre distance seen (the simulation searches within 0.5 m), m
  double us_per_agent_step = 0;  // planner wall time per agent per control step (governor update or
                                 // conflict check + QPs), µs
  double rtf = 0;                // real-time factor of the whole flight (simulated / wall time)
  // D-MPC only:
  double us_per_qp = 0;     // wall time per QP (solve time / QPs), µs
  double evals_per_qp = 0;  // SLSQP objective evaluations per QP
  std::uint64_t qps = 0, relaxed = 0, failed = 0, yields = 0;
};

// Called after every step (tests recompute metrics from the simulation's states).
using StepObserver = std::function<void(const sim::Simulation&)>;

// Flies w with method m. The D-ERG variants use w.sim's governor settings with the method's DSM
// and protocol; the D-MPC uses o.dmpc with the workspace from the room (minus R + ws_margin),
// the closed-loop model from the Lee gains and speed bounds κ (w.sim.governor.kappa). On an
// invalid configuration an empty result and `err`.
FlightResult fly(const scenario::SwapWorkload& w, Method m, const FlightOptions& o, Error& err,
                 const StepObserver& observe = {});

// The D-MPC configuration fly() uses for w (exposed for tests and documentation).
DmpcConfig dmpc_config_for(const scenario::SwapWorkload& w, const FlightOptions& o);

}  // namespace derg::baselines
