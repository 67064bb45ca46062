// Cost of one simulation snapshot (core/sim/snapshot.h, docs/history.md): saving into a warm
// snapshot (its buffers reused, as the history ring does), restoring it, and one governed step
// for comparison, for N agents on a lossy channel (kept copies and memory in the inboxes).
// Counters: bytes of one snapshot.
#include "core/sim/simulation.h"

#include <benchmark/benchmark.h>
#include <omp.h>

#include <cmath>
#include <memory>
#include <string>

using namespace derg;

namespace {

// N agents on a 0.6 m grid in two layers, in a room scaled to fit them, flown for 0.5 s towards
// their mirror images.
std::unique_ptr<sim::Simulation> flying_swarm(int n) {
  sim::SimConfig c;
  const int side = static_cast<int>(std::ceil(std::sqrt(n / 2.0)));
  const double span = 0.6 * side;
  c.world.room.min = Vec3(-span / 2 - 0.5, -span / 2 - 0.5, 0.0);
  c.world.room.max = Vec3(span / 2 + 0.5, span / 2 + 0.5, 2.5);
  for (int i = 0; i < n; ++i) {
    sim::AgentSetup a;
    a.p0 = Vec3(-span / 2 + 0.6 * (i % side), -span / 2 + 0.6 * ((i / side) % side), 0.8 + 0.7 * (i / (side * side)));
    c.agents.push_back(a);
  }
  c.channel.loss = 0.2;
  c.channel.delay = 0.004;
  auto s = std::make_unique<sim::Simulation>(c);
  for (int i = 0; i < n; ++i)
    s->set_target(i, Vec3(-s->states()[i].p.x(), -s->states()[i].p.y(), s->states()[i].p.z()));
  s->run_until(0.5);
  return s;
}

void BM_SnapshotSave(benchmark::State& state) {
  omp_set_num_threads(1);
  auto s = flying_swarm(static_cast<int>(state.range(0)));
  sim::SimSnapshot snap;
  s->save(snap);  // warm: buffers allocated
  for (auto _ : state) {
    s->save(snap);
    benchmark::DoNotOptimize(snap.step_count);
  }
  state.counters["bytes"] = static_cast<double>(snap.bytes());
}
BENCHMARK(BM_SnapshotSave)->Arg(16)->Arg(512)->Unit(benchmark::kMicrosecond);

void BM_SnapshotRestore(benchmark::State& state) {
  omp_set_num_threads(1);
  auto s = flying_swarm(static_cast<int>(state.range(0)));
  sim::SimSnapshot snap;
  s->save(snap);
  for (auto _ : state) {
    if (const Error e = s->restore(snap)) state.SkipWithError(e.message.c_str());
    benchmark::DoNotOptimize(s->step_count());
  }
}
BENCHMARK(BM_SnapshotRestore)->Arg(16)->Arg(512)->Unit(benchmark::kMicrosecond);

void BM_GovernedStepForComparison(benchmark::State& state) {
  omp_set_num_threads(1);
  auto s = flying_swarm(static_cast<int>(state.range(0)));
  for (auto _ : state) s->step();
}
BENCHMARK(BM_GovernedStepForComparison)->Arg(16)->Arg(512)->Unit(benchmark::kMicrosecond);

}  // namespace

BENCHMARK_MAIN();
