// One governor update (docs/theory.md §11) per DSM type and protocol with 0, 8 and 32 neighbours.
// Neighbours sit on a ring around the agent, half of them inside the influence region.
// DSM index 3 is the trajectory DSM with the early stop disabled: always the full horizon
// (2 s at 10 ms, 200 RK4 + controller steps), the worst case; index 4 the invariance DSM (§3.4).
#include "core/governor/governor.h"
#include "core/governor/governor_model.h"

#include <benchmark/benchmark.h>

#include <cmath>
#include <vector>

using namespace derg;
using namespace derg::governor;

static void BM_GovernorUpdate(benchmark::State& state) {
  const bool full = state.range(0) == 3;
  const auto dsm = full                  ? DsmType::Trajectory
                   : state.range(0) == 4 ? DsmType::Invariance
                                         : static_cast<DsmType>(state.range(0));
  const auto proto = static_cast<Protocol>(state.range(1));
  const int n_nb = static_cast<int>(state.range(2));
  GovernorConfig cfg;
  cfg.dsm = dsm;
  cfg.protocol = proto;
  world::World world;
  model::VehicleParams prm;
  control::LeeGains gains;
  Error err;
  ModelPtr m = make_model(cfg, world, prm, gains, 0.1, err);
  if (!m) {
    state.SkipWithError(err.message.c_str());
    return;
  }
  if (full) m->pred.terminal = nullptr;
  std::vector<Message> inbox(n_nb);
  for (int j = 0; j < n_nb; ++j) {
    const double a = 2.0 * M_PI * j / std::max(1, n_nb), rad = (j % 2) ? 0.9 : 1.6;
    Message& msg = inbox[j];
    msg.sender = j + 1;
    msg.stamp = 0.0;
    msg.v = msg.p = Vec3(rad * std::cos(a), rad * std::sin(a), 1.0);
    msg.p0 = msg.v;
    msg.p1 = msg.v + Vec3(0.2, 0.0, 0.0);
    msg.radius = 0.05;
  }
  model::QuadState x;
  x.p = Vec3(0.05, -0.02, 1.0);
  x.v = Vec3(0.3, 0.1, 0.0);
  x.f = prm.hover_motors();
  State st;
  reset(*m, st, Vec3(0.0, 0.0, 1.0));
  Input in;
  in.id = 0;
  in.t = 0.002;
  in.x = &x;
  in.r = Vec3(1.5, 0.5, 1.2);
  in.inbox = inbox;
  Diagnostics diag;
  for (auto _ : state) {
    st.v = Vec3(0.0, 0.0, 1.0);
    update(*m, st, in, &diag);
    benchmark::DoNotOptimize(st.v);
    benchmark::ClobberMemory();
  }
  state.SetLabel(std::string(full ? "trajectory(full horizon)" : kDsmTypeNames[static_cast<int>(dsm)]) + "/" +
                 kProtocolNames[state.range(1)] + "/nb=" + std::to_string(n_nb));
}

BENCHMARK(BM_GovernorUpdate)->ArgsProduct({{0, 1, 2, 3, 4}, {0, 1}, {0, 8, 32}})->Unit(benchmark::kMicrosecond);

BENCHMARK_MAIN();
