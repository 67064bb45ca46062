// Governor configuration and per-step diagnostics (docs/theory.md §2, §3, §6, §7, §11).
// The governor owns these structs; the simulation only stores and forwards them.
// Every GovernorConfig field says unit, default and valid range; make_model() checks them and
// names the offending field.
#pragma once

#include "core/common/types.h"

#include <array>
#include <cstdint>

namespace derg::governor {

// Dynamic safety margin (§3): traditional Lyapunov P (§3.2), optimally aligned P (§3.3),
// forward prediction of the full nonlinear closed loop (§3.5), or invariant polygons found offline
// by a nonlinear program (§3.4).
enum class DsmType : std::uint8_t { Lyapunov, OptimalLyapunov, Trajectory, Invariance };
inline constexpr std::array<const char*, 4> kDsmTypeNames{"lyapunov", "optimal_lyapunov", "trajectory", "invariance"};
// Exchange protocol (§6, §7): fixed reference spheres or adaptive trajectory tubes.
enum class Protocol : std::uint8_t { Spheres, Tubes };
inline constexpr std::array<const char*, 2> kProtocolNames{"spheres", "tubes"};
// Agent part of the navigation field (§2.4, §2.6): the attraction slides along the neighbours in
// reach, or the classic sum of attraction, repulsion and circulation.
enum class AgentField : std::uint8_t { Sliding, Repulsive };
inline constexpr std::array<const char*, 2> kAgentFieldNames{"sliding", "repulsive"};

struct GovernorConfig {
  DsmType dsm = DsmType::OptimalLyapunov;  // DSM family, default optimally aligned (§3.3)
  Protocol protocol = Protocol::Tubes;     // exchange protocol, default adaptive tubes (§7)

  // --- DSM scaling (§3.1) ---
  double kappa = 1.5;  // normalised DSM gain ≈ max reference speed along a unit field, m/s; default 1.5, valid (0, 10]
  double rho_max = 1.5;  // cap on the navigation field norm ‖ρ‖ (so ‖v̇‖ ≤ κ·rho_max), 1; default 1.5, valid [1, 10]
  double dsm_length =
      0.1;  // normalising length of distance-type DSM terms (walls, obstacles, agent pairs), m; default 0.1, valid (0, 10]

  // --- Lyapunov functions (§3.2, §3.3) ---
  double epsilon = 0.5;  // cross-term weight ε of the traditional P (§3.2), 1; default 0.5, valid (0, 1)
  double lyap_decay =
      0.5;  // decay rate μ imposed on the optimal P: A_clᵀP + PA_cl ⪯ −μP (§3.3), 1/s; default 0.5, valid [0, 2·min k_d)

  // --- thrust constraint (§4.4) ---
  double motor_torque_reserve =
      0.02;  // per-motor thrust Δf kept for attitude torques: T ∈ [4(f_min+Δf), 4(f_max−Δf)], N; default 0.02, valid [0, (f_max−f_min)/2)

  // --- navigation field (§2) ---
  double eta = 0.04;      // attraction smoothing radius η (§2.1), m; default 0.04, valid (0, 1]
  double zeta_w = 0.3;    // wall/floor/ceiling influence margin ζ_w (§2.2), m; default 0.3, valid (delta_w, 5]
  double delta_w = 0.04;  // wall static safety margin δ_w (§2.2), m; default 0.04, valid (0, zeta_w)
  double zeta_o = 0.4;    // cylinder influence margin ζ_o (§2.3), m; default 0.4, valid (delta_o, 5]
  double delta_o = 0.04;  // cylinder static margin δ_o (§2.3), m; default 0.04, valid (0, zeta_o)
  double alpha_o = 0.15;  // cylinder circulation gain α_o (§2.3), 1; default 0.15, valid [0, 1]
  double zeta_a = 0.15;   // agent influence margin ζ_a (§2.4), m; default 0.15, valid (delta_a, 5]
  double delta_a = 0.03;  // agent static margin δ_a (§2.4), m; default 0.03, valid (0, zeta_a)
  double alpha_a = 0.15;  // agent circulation gain α_a (§2.4), 1; default 0.15, valid [0, 1]
  AgentField agent_field = AgentField::Sliding;  // agent field (§2.6), default sliding

  // --- agent separation geometry (§2.4, §6, §7) ---
  double sphere_radius =
      0.4;  // sphere radius S of the sphere protocol (§6.1; adaptive spheres: the largest, §6.4), m; default 0.4, valid (0, 2]
  double tube_radius_max =
      0.3;  // cap S⊥_max on the adaptive tube / level-ball radius (§7 step 2), m; default 0.3, valid (0, 2]
  bool agent_xy_only = false;  // agent distance measured in xy only (vertical-cylinder separation, §2.4), default false
  double agent_z_scale =
      1.0;  // vertical distances divided by this in the agent metric (downwash; ≥ 1 keeps it conservative), 1; default 1, valid [1, 10]

  // --- trajectory prediction (§3.5) ---
  double pred_horizon = 2.0;  // prediction horizon T, s; default 2.0, valid [0.05, 10]; horizon/pred_dt ≤ 2000
  double pred_dt = 0.01;      // prediction step (controller and RK4 step), s; default 0.01, valid [0.0005, 0.05]

  // --- exchange robustness (§6.3) ---
  double neighbour_timeout =
      0.1;  // a message older than this is stale (pass ChannelConfig::timeout), s; default 0.1, valid (0, 100]
  double neighbour_growth =
      2.5;  // a neighbour's tube may grow by this × (κ·rho_max) × age since its stamp, 1; default 2.5, valid [1, 10]

  // --- adaptive spheres (§6.4) ---
  bool sphere_adaptive =
      true;  // sphere protocol: broadcast the own level ball (≤ sphere_radius) instead of S and add the pair DSM; default true
  // --- measurement error (docs/robustness.md §4) ---
  double error_position =
      0.0;  // bound on ‖p̃ − p‖ the margins cover (measured vs true position), m; default 0, valid [0, 0.1]
  double error_velocity =
      0.0;  // bound on ‖ṽ − ṗ‖ the margins cover (measured vs true velocity), m/s; default 0, valid [0, 1]
  // --- model gap (docs/robustness.md §5) ---
  bool model_margin_auto =
      true;  // cover the measured model gap of the Crazyflie: μ_model(x) of governor::model_gap_cover() inside its envelope, refused outside it and for other vehicle types; default true (robustness §5 "Cover")
  double model_margin =
      0.0;  // μ_model: deviation of the full quadrotor loop from the linear model the margins cover (with model_margin_auto: the least the cover's margin may be), m; default 0, valid [0, 0.3]
  // --- non-cooperative movers (§15) ---
  double alpha_m =
      0.5;  // mover circulation gain α_m: how strongly v goes round a mover rather than ahead of it (§15 "Retreat"), 1; default 0.5, valid [0, 1]
  // --- invariance DSM (§3.4) ---
  double invariance_vertices =
      32;  // vertex pairs N of the invariant polygons (2N vertices each), 1; default 32, valid integers in [8, 128]
};

// Names of the DSM terms, in the order of Diagnostics::dsm.
enum DsmTerm : int {
  kDsmThrust = 0,  // total-thrust interval (Lyapunov Γ_T, §3.2/3.3, or predicted thrust, §3.5)
  kDsmWalls,       // room walls, floor and ceiling (min over the six planes)
  kDsmObstacles,   // vertical cylinders
  kDsmAgents,      // pairwise separation of tubes (§7 step 5) or adaptive spheres (§6.4)
  kDsmOwnSet,      // own sphere S (§6.1) or own tube/level ball ≤ S⊥_max (§7 step 2)
  kDsmTerminal,    // terminal invariant-set check of the prediction (§3.5 last paragraph)
  kDsmStale,       // 0 when a nearby neighbour's message is older than the timeout (§6.3)
  kDsmCount
};
inline constexpr std::array<const char*, kDsmCount> kDsmNames{"thrust",  "walls",    "obstacles",      "agents",
                                                              "own set", "terminal", "stale neighbour"};

// Navigation-field terms (Diagnostics::nf), all vectors in world frame, 1 (unitless field).
enum NfTerm : int {
  kNfAttraction = 0,  // (r − v)/max(‖r − v‖, η) (§2.1)
  kNfWalls,           // Σ wall/floor/ceiling repulsion (§2.2)
  kNfObstacles,       // Σ cylinder radial repulsion (§2.3)
  kNfObstacleCirc,    // Σ cylinder circulation (§2.3)
  kNfAgents,          // Σ agent repulsion (§2.4)
  kNfAgentCirc,       // Σ agent circulation (§2.4)
  kNfCount
};
inline constexpr std::array<const char*, kNfCount> kNfNames{"attraction",           "walls",  "obstacles",
                                                            "obstacle circulation", "agents", "agent circulation"};

inline constexpr double kDsmInactive = 1e9;  // value of a DSM term that does not constrain
inline constexpr int kPredDiagPoints = 32;   // predicted positions kept for drawing

// N zero vectors (Eigen's default constructor leaves a Vec3 uninitialised, also inside `{}`).
template <std::size_t N>
std::array<Vec3, N> zero_vec3s() {
  std::array<Vec3, N> a;
  for (Vec3& x : a) x.setZero();
  return a;
}

struct Diagnostics {
  std::array<double, kDsmCount> dsm{};  // each DSM term before clipping, m/s (kDsmInactive when inactive)
  std::array<double, 6> dsm_planes{};   // wall DSM per room plane (world::Room::kPlaneNames order), m/s
  int active = -1;                      // index of the smallest DSM term (DsmTerm), -1 if none
  int active_plane = -1;                // most constraining room plane (0..5), -1 if none
  int active_neighbour = -1;            // sender id of the most constraining neighbour, -1 if none
  double delta = 0.0;                   // Δ = max(0, min dsm), m/s
  std::array<Vec3, kNfCount> nf = zero_vec3s<kNfCount>();  // each navigation-field term, 1
  Vec3 rho = Vec3::Zero();                                 // total navigation field ρ after projection and cap, 1
  bool projected = false;                                  // the δ-boundary projection changed ρ (§2.5)
  int n_projection = 0;                                    // number of constraints inside their δ layer
  bool rho_capped = false;                                 // ‖ρ‖ was cut to rho_max
  Vec3 v = Vec3::Zero();                                   // applied reference after the update, m
  Vec3 r = Vec3::Zero();                                   // target as given, m
  Vec3 r_clamped = Vec3::Zero();  // target clamped into the room minus (R_a + δ_w), m (§11 item 11)
  Vec3 tube_p0 = Vec3::Zero();    // own tube axis start (sphere: v), m
  Vec3 tube_p1 = Vec3::Zero();    // own tube axis end (sphere: v), m
  double tube_radius = 0.0;       // own sphere / tube radius as broadcast, m
  int n_neighbours =
      0;  // neighbours in the inbox (self excluded; with spheres the simulation delivers only those that can act)
  int n_stale = 0;               // of which older than neighbour_timeout
  double min_agent_slack = 1e9;  // smallest pair slack g = d − 2R − s_ij − inflation, m
  bool floor_ignored = false;    // floor DSM ignored: body not yet clear of the floor (take-off)
  // Error state of the update (§3.2), from which phase_plane() draws the inset on demand.
  bool has_error_state = false;  // e, ed and v_prev are set (false: v held on a non-finite input)
  Vec3 e = Vec3::Zero();         // p − v before the step (measured), m
  Vec3 ed = Vec3::Zero();        // ṗ (measured), m/s
  Vec3 v_prev = Vec3::Zero();    // applied reference before the step, m
  // Trajectory prediction (trajectory DSM only) for drawing, subsampled evenly over the horizon.
  std::array<Vec3, kPredDiagPoints> pred = zero_vec3s<kPredDiagPoints>();  // predicted positions, m
  int n_pred = 0;                                                          // valid entries of pred
};

}  // namespace derg::governor
