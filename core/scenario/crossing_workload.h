// The UTM-style crossing workload of `derg bench --compare dmpc`: K streams of drones in single
// file, every stream flying straight through one crossing point, the streams' headings spread over
// half a turn (K = 4: 0°, 45°, 90°, 135°), all at one altitude. The leading drone of every stream
// starts `lead` from the crossing point, so the first drones of all streams meet there at about
// the same time, and every later one meets the other streams' traffic. Every drone flies the same
// distance L = 2·lead + (n_s − 1)·spacing along its heading (n_s drones per stream), so the files
// keep their order. SI units.
#pragma once

#include "core/governor/governor_config.h"
#include "core/scenario/swap_workload.h"

namespace derg::scenario {

struct CrossingSpec {
  int agents = 16;         // N, dealt to the streams in turn (drone i in stream i mod K)
  int streams = 4;         // K; valid [1, 16]
  double spacing = 0.6;    // distance between drones of one stream, m
  double lead = 1.0;       // distance of each stream's leading drone from the crossing point, m
  double altitude = 1.5;   // flight altitude (the room is 2·altitude high), m
  double clearance = 1.5;  // horizontal room margin around the starts and goals, m
  governor::DsmType dsm = governor::DsmType::Lyapunov;
  governor::Protocol protocol = governor::Protocol::Tubes;
  double agent_radius = 0.15;  // R, m
  double kappa = 1.0;          // κ, m/s
};

// Builds the workload (its sphere_radius is 0). Stream k has heading u_k = (cos θ_k, sin θ_k, 0),
// θ_k = π k / K; its j-th drone starts at c − (lead + j·spacing) u_k and its goal is start + L u_k.
SwapWorkload make_crossing(const CrossingSpec& spec);

}  // namespace derg::scenario
