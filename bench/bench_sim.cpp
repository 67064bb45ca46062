// Physics + controller cost: one control period (controller once,
// two RK4 physics substeps at 1 kHz) for N agents, bare and inside the full Simulation::step()
// in direct mode (adds the measured-state copy, violation detection and the step record).
#include "core/control/lee_controller.h"
#include "core/model/quadrotor.h"
#include "core/sim/simulation.h"

#include <benchmark/benchmark.h>
#include <omp.h>

#include <cmath>

using namespace derg;

namespace {

// N agents on a grid at 0.5 m spacing in a room scaled to fit them.
sim::SimConfig grid_swarm(int n, bool governor) {
  sim::SimConfig c;
  c.use_governor = governor;
  const int side = static_cast<int>(std::ceil(std::sqrt(n / 2.0)));
  const double span = 0.5 * side;
  c.world.room.min = Vec3(-span / 2 - 0.5, -span / 2 - 0.5, 0.0);
  c.world.room.max = Vec3(span / 2 + 0.5, span / 2 + 0.5, 2.5);
  for (int i = 0; i < n; ++i) {
    sim::AgentSetup a;
    a.p0 = Vec3(-span / 2 + 0.5 * (i % side), -span / 2 + 0.5 * ((i / side) % side), 0.8 + 0.7 * (i / (side * side)));
    c.agents.push_back(a);
  }
  return c;
}

void BM_ControllerAndPhysics(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0));
  omp_set_num_threads(1);
  model::VehicleParams prm;
  control::LeeGains g;
  std::vector<model::QuadState> xs(n);
  for (int i = 0; i < n; ++i) {
    xs[i].p = Vec3(0.01 * i, 0.0, 1.0);
    xs[i].f = prm.hover_motors();
  }
  for (auto _ : state) {
    for (int i = 0; i < n; ++i) {
      const auto u = control::lee_control(prm, g, xs[i], Vec3(0.01 * i + 0.3, 0.2, 1.2));
      model::rk4_step(prm, u.f_cmd, 1e-3, 0.0, xs[i]);
      model::rk4_step(prm, u.f_cmd, 1e-3, 0.0, xs[i]);
    }
    benchmark::DoNotOptimize(xs.data());
  }
  state.counters["us_per_agent"] = benchmark::Counter(
      static_cast<double>(n) * 1e-6, benchmark::Counter::kIsIterationInvariantRate | benchmark::Counter::kInvert);
}
BENCHMARK(BM_ControllerAndPhysics)->Arg(1)->Arg(16)->Arg(256)->Arg(4096)->Unit(benchmark::kMicrosecond);

void BM_SimulationStepDirect(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0));
  const int threads = static_cast<int>(state.range(1));
  omp_set_num_threads(threads);
  sim::Simulation s(grid_swarm(n, false));
  for (int i = 0; i < n; ++i) s.set_target(i, s.states()[i].p + Vec3(0.2, 0.1, 0.0));
  for (auto _ : state) s.step();
  state.counters["us_per_agent"] = benchmark::Counter(
      static_cast<double>(n) * 1e-6, benchmark::Counter::kIsIterationInvariantRate | benchmark::Counter::kInvert);
  // Real-time factor: simulated seconds per wall second.
  state.counters["realtime_factor"] = benchmark::Counter(0.002, benchmark::Counter::kIsIterationInvariantRate);
}
BENCHMARK(BM_SimulationStepDirect)->ArgsProduct({{1, 16, 256, 4096}, {1, 2}})->Unit(benchmark::kMicrosecond);

// The same swarm governed (Lyapunov DSM, sphere protocol: the configuration of the 4096-agent
// real-time target), after half a second of flight.
void BM_SimulationStepGovernedSpheres(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0));
  const int threads = static_cast<int>(state.range(1));
  omp_set_num_threads(threads);
  sim::SimConfig c = grid_swarm(n, true);
  c.governor.dsm = governor::DsmType::Lyapunov;
  c.governor.protocol = governor::Protocol::Spheres;
  sim::Simulation s(c);
  for (int i = 0; i < n; ++i) s.set_target(i, s.states()[i].p + Vec3(0.2, 0.1, 0.0));
  s.run_until(0.5);
  for (auto _ : state) s.step();
  state.counters["us_per_agent"] = benchmark::Counter(
      static_cast<double>(n) * 1e-6, benchmark::Counter::kIsIterationInvariantRate | benchmark::Counter::kInvert);
  state.counters["realtime_factor"] = benchmark::Counter(0.002, benchmark::Counter::kIsIterationInvariantRate);
}
BENCHMARK(BM_SimulationStepGovernedSpheres)->ArgsProduct({{256, 4096}, {1, 2}})->Unit(benchmark::kMicrosecond);

}  // namespace

BENCHMARK_MAIN();
