// The per-agent Explicit Reference Governor (docs/theory.md §1, §11): the interface the
// simulation calls. One shared, read-only Model (configuration and everything precomputed from
// it, e.g. Lyapunov matrices) and one small State per agent.
//
//   v ← v + Ts · Δ · ρ,     Δ = max(0, min_j Δ_j)      (§1, §11)
#pragma once

#include "core/common/error.h"
#include "core/common/types.h"
#include "core/control/lee_controller.h"
#include "core/governor/governor_config.h"
#include "core/model/quadrotor.h"
#include "core/model/vehicle_params.h"
#include "core/world/room.h"

#include <array>
#include <memory>
#include <span>
#include <string>
#include <vector>

namespace derg::governor {

// What an agent broadcasts each governor step (docs/theory.md §6, §7).
struct Message {
  int sender = -1;         // agent index
  double stamp = -1.0;     // simulation time the message was made, s (< 0: never received)
  Vec3 v = Vec3::Zero();   // applied reference, m
  Vec3 p = Vec3::Zero();   // measured position, m
  Vec3 p0 = Vec3::Zero();  // tube axis start, m (sphere protocol: = v)
  Vec3 p1 = Vec3::Zero();  // tube axis end, m (sphere protocol: = v)
  double radius = 0.0;     // sphere radius S or adaptive tube radius S⊥, m
};

// Read-only model shared by all agents: config plus precomputed quantities.
class Model;
struct ModelDeleter {
  void operator()(Model*) const;
};
using ModelPtr = std::unique_ptr<Model, ModelDeleter>;

// Builds the model. Returns null and fills `err` when the configuration is invalid, including
// when it breaks the sampled-data or inflation condition for the governor period Ts, s
// (conditions.h, docs/robustness.md §2, §3).
ModelPtr make_model(const GovernorConfig& cfg, const world::World& world, const model::VehicleParams& prm,
                    const control::LeeGains& gains, double agent_radius, Error& err, double Ts = 0.002);

// A non-cooperative mover as one governed agent sees it (docs/theory.md §15): a person or a
// hand-flown drone that sends no message. Its body is the vertical capsule of radius `radius`
// around the segment from (x, y, z0) to (x, y, z1) (a drone: z0 = z1, a sphere), measured now;
// wherever it goes within the governor's reaction time it stays inside that capsule grown by
// `reach` (its speed bound × the reaction time, m).
struct Mover {
  double x = 0.0, y = 0.0;    // axis, m
  double z0 = 0.0, z1 = 0.0;  // axis ends, m (z0 ≤ z1)
  double radius = 0.0;        // body radius, m
  double reach = 0.0;         // growth of the body over the reaction time, m
  int agent = -1;             // a hand-flown drone's agent index (-1: a person)
};

struct State {
  Vec3 v = Vec3::Zero();  // applied reference, m
  Message last_msg;       // what this agent broadcast last
  bool started = false;   // v initialised to the measured position
};

// Starts the governor at the measured position (docs/theory.md §11 item 5).
void reset(const Model& m, State& st, const Vec3& p0);

// Everything one update needs from this agent.
struct Input {
  int id = 0;                           // agent index
  double t = 0.0;                       // simulation time, s
  double Ts = 0.002;                    // governor period, s
  const model::QuadState* x = nullptr;  // measured state (possibly noisy)
  Vec3 r = Vec3::Zero();                // operator target, m
  std::span<const Message> inbox;       // latest message of each neighbour in range (stamps say age)
  // More of the same, by pointer (the simulation's shared message store, no per-receiver copies);
  // the update reads inbox, then inbox_refs, as one list. Pointers must stay valid for the call.
  std::span<const Message* const> inbox_refs;
  // Non-cooperative movers (docs/theory.md §15); empty in the common case (no cost then).
  std::span<const Mover> movers;
};

// One governor step: updates st.v and st.last_msg; fills diag if not null.
void update(const Model& m, State& st, const Input& in, Diagnostics* diag);

// The phase-plane inset of one agent's update (docs/theory.md §3.2): error e and rate ė along
// `dir`, level set V_dir ≤ Γ with V_dir = [e ė] P [e ė]ᵀ; V and Γ are those of the term `term`:
// the thrust set along the commanded acceleration error when thrust is active, the active wall
// along its inward normal, otherwise the own set along the error. Computed on demand (the GUI
// asks for the selected agent only) from the update's diagnostics.
struct PhasePlane {
  int term = -1;              // DsmTerm the inset shows; -1: no inset (v held)
  Vec3 dir = Vec3::UnitX();   // unit direction in world
  double e = 0.0;             // (p − v)·dir, m
  double edot = 0.0;          // ṗ·dir, m/s
  std::array<double, 4> P{};  // 2x2 P along dir, row-major
  double V = 0.0;             // Lyapunov value of that term (full 6-D state)
  double Gamma = 0.0;         // its level Γ
  // Invariance DSM (§3.4) with equal gains: the term's invariant polygon in the slice, scaled to
  // the term's budget, counter-clockwise (empty: the level set xᵀPx ≤ Γ is the set); V and Γ are
  // then the squared ratio of the row's bound to its budget, and 1.
  std::vector<std::array<double, 2>> polygon;
};
PhasePlane phase_plane(const Model& m, const Diagnostics& d);

// Time the interaction radius allows to hear a neighbour on a lossy channel, s (the channel widens
// its delivery filter for the rest of its discovery time).
inline constexpr double kDiscoverTime = 0.02;

// Centre-to-centre distance between two agents' positions beyond which neither can affect the
// other's update (largest interaction distance, m), given `max_extent`: the largest distance from
// any agent's position to any point of the object (sphere or tube, radius included) it last
// broadcast, and `max_age`, the age of a message when it is delivered (channel delay plus the
// steps of the exchange), s. For one pair, `max_extent` may be the mean of the two agents'
// extents. With deliver_all_in_radius the channel delivers every message within min(channel range,
// this); otherwise it filters with SphereReach or TubeReach, which leave out only what cannot act.
double interaction_radius(const Model& m, double max_extent, double max_age);
// Whether a neighbour's message can act in the update of an agent whose reference is `v_own`,
// read at time `t_read` with period `Ts`: false only when its pair slack g (§2.4 with §6.3's
// inflation for the message's age) exceeds ζ_a (plus, on a `lossy` channel, the closing distance
// of the time allowed to hear a neighbour, as in interaction_radius()). The update skips such a
// neighbour; leaving it out of the inbox changes only the diagnostics n_neighbours, n_stale,
// min_agent_slack and active_neighbour. Exact for the sphere protocol, where an agent's own object
// is its reference; with tubes always true here (the channel filters tubes with TubeReach).
// `v_nb` and `stamp` are the message's reference and stamp.
bool neighbour_can_act(const Model& m, const Vec3& v_own, const Vec3& v_nb, double stamp, double t_read, double Ts,
                       bool lossy);
// The same test in a form for many pairs: with the sphere protocol (`exact`), a message of age a
// can act iff ‖W(v_nb − v_own)‖ ≤ reach(a), W = diag(metric) the agent metric (§2.4).
// Adaptive spheres (docs/theory.md §6.4): the reach counts the two broadcast radii instead of 2S,
// the neighbour's grown with its age as the update grows it, the receiver's own grown by two steps
// at the same rate (its next update's radius; a message this leaves out has a slack near ζ_a, where
// no term acts, so the next delivery brings it in time).
// An adaptive sphere's broadcast radius r grown by rate·t, never beyond S = s_max, m
// (docs/theory.md §6.4). The update passes (neighbour_growth − 1, u_max·(a + Ts)), the delivery
// filter ((neighbour_growth − 1)·u_max, elapsed time).
inline double grown_sphere_radius(double r, double s_max, double rate, double t) {
  return std::min(s_max, std::max(0.0, r) + rate * t);
}
struct SphereReach {
  bool exact = false;          // sphere protocol (otherwise every message can act)
  Vec3 metric = Vec3::Ones();  // W
  double base = 0.0;           // reach of a message of age 0 between spheres of radius S, m
  double u_max = 0.0;          // growth of the reach with age, m/s
  bool adaptive = false;       // adaptive spheres: the radii count as broadcast
  double s_max = 0.0;          // S, m
  double growth_rate = 0.0;    // (neighbour_growth − 1)·u_max, m/s
  double Ts = 0.002;           // governor period, s
  // Largest reach, both radii S.
  double reach(double age) const { return base + u_max * std::max(0.0, age); }
  // Reach for the receiver's and the sender's broadcast radii (r_own, r_nb, m).
  double reach(double age, double r_own, double r_nb) const {
    const double a = std::max(0.0, age);
    double r = base + u_max * a;
    if (adaptive)
      r -= 2.0 * s_max - grown_sphere_radius(r_own, s_max, growth_rate, 2.0 * Ts) -
           grown_sphere_radius(r_nb, s_max, growth_rate, a + Ts);
    return r;
  }
  bool can_act(const Vec3& w_own, const Vec3& w_nb, double age) const {  // w = W·v
    const double r = reach(age);
    return !((w_nb - w_own).squaredNorm() > r * r);  // NaN: can act
  }
  bool can_act(const Vec3& w_own, const Vec3& w_nb, double age, double r_own, double r_nb) const {
    const double r = reach(age, r_own, r_nb);
    return !((w_nb - w_own).squaredNorm() > r * r);  // NaN: can act
  }
};
SphereReach sphere_reach(const Model& m, double Ts, bool lossy);
// The delivery filter of the tube protocol (docs/theory.md §6.3 "Which messages can act"). A
// capsule (axis p0–p1, radius r) seen in the agent metric W: its axis midpoint W·(p0 + p1)/2 and
// how far it reaches from there, ½‖W(p1 − p0)‖ + max(0, r). The update's pair slack is at least
// ‖c_own − c_nb‖ − reach_own − reach_nb − 2R_a − inflation(age), so a message can act only if
// that distance is at most base + reach_own + reach_nb + rate·age. The own object is the
// receiver's newest broadcast; its next update's tube is taken to lie within
// neighbour_growth·u_max·2Ts of it, the bound the update assumes of a neighbour's tube (§6.3).
struct TubeObject {
  Vec3 c = Vec3::Zero();  // W·(p0 + p1)/2
  double reach = 0.0;     // ½‖W(p1 − p0)‖ + max(0, radius), m
};
struct TubeReach {
  bool exact = false;          // tube protocol (otherwise not used)
  Vec3 metric = Vec3::Ones();  // W
  double base = 0.0;           // reach of a message of age 0 between point objects, m
  double rate = 0.0;           // growth of the reach with age (neighbour_growth·u_max), m/s
  TubeObject object(const Message& msg) const {
    const Vec3 a = metric.cwiseProduct(msg.p0), b = metric.cwiseProduct(msg.p1);
    return {0.5 * (a + b), 0.5 * (b - a).norm() + std::max(0.0, msg.radius)};
  }
  double reach(const TubeObject& own, const TubeObject& nb, double age) const {
    return base + own.reach + nb.reach + rate * std::max(0.0, age);
  }
  bool can_act(const TubeObject& own, const TubeObject& nb, double age) const {
    const double r = reach(own, nb, age);
    return !((nb.c - own.c).squaredNorm() > r * r);  // NaN: can act
  }
};
TubeReach tube_reach(const Model& m, double Ts, bool lossy);
// The object an agent broadcast reaches this far from its position p (radius included), m.
double message_extent(const Message& msg);
// A bound on message_extent() while the agent's DSM terms hold (docs/robustness.md, "First
// contact"): spheres 2S (‖p − v‖ ≤ S, radius S); tubes 2·√(V̄·max[P⁻¹]₁₁) + S⊥_max, with V̄ the
// largest position-aligned V inside the thrust level set (error and capsule axis each within
// that reach of v, the tube radius held at S⊥_max). m.
double message_extent_bound(const Model& m);

}  // namespace derg::governor
