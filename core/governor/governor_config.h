// Governor configuration and per-step diagnostics (erg-theory.md §2, §3, §6, §7, §11).
// The governor issue owns this file; the simulation only stores and forwards these structs.
#pragma once

#include "core/common/types.h"

#include <array>
#include <cstdint>

namespace derg::governor {

enum class DsmType : std::uint8_t { Lyapunov, OptimalLyapunov, Trajectory };
enum class Protocol : std::uint8_t { Spheres, Tubes };

struct GovernorConfig {
  DsmType dsm = DsmType::Lyapunov;
  Protocol protocol = Protocol::Spheres;
  double kappa = 1.5;  // normalised DSM gain ≈ max reference speed, m/s (§3.1)
};

// Names of the DSM terms, in the order of Diagnostics::dsm.
enum DsmTerm : int { kDsmThrust = 0, kDsmWalls, kDsmObstacles, kDsmAgents, kDsmCount };

struct Diagnostics {
  std::array<double, kDsmCount> dsm{};  // each DSM term before clipping (large when inactive)
  int active = -1;                      // index of the smallest DSM term, -1 if none
  double delta = 0.0;                   // Δ = max(0, min dsm)
  Vec3 rho = Vec3::Zero();              // total navigation field ρ
  Vec3 v = Vec3::Zero();                // applied reference after the update, m
  Vec3 r = Vec3::Zero();                // target, m
};

}  // namespace derg::governor
