// The radio channel between the agents' governors (architecture.md "One step, as data", the
// exchange): what each agent broadcast at a governor step goes in, per-receiver inboxes come out.
//
// `Channel` is the interface the simulation drives; `RadioChannel` is the simulated radio (delay
// in whole governor steps, independent loss per message and receiver, a range, staleness, and a
// delivery filter that leaves out messages that cannot act in the receiver's next update). Another
// transport (e.g. a DDS one) implements the same interface: it takes the same per-step
// broadcasts and gives inboxes of the same form, whatever it does in between.
#pragma once

#include "core/governor/governor.h"
#include "core/model/quadrotor.h"
#include "core/sim/neighbour_list.h"
#include "core/world/neighbour_grid.h"

#include <cstdint>
#include <memory>
#include <span>
#include <string>
#include <vector>

namespace derg::sim {

struct ChannelSnapshot;  // snapshot.h

struct ChannelConfig {
  double range = 1e9;    // broadcast range, m (centre to centre); valid > 0
  double delay = 0.0;    // latency, s, rounded to whole governor steps; valid [0, 1]
  double loss = 0.0;     // probability that one message to one receiver is lost; valid [0, 0.999]
  double timeout = 0.1;  // a neighbour's message older than this is stale, s; valid > 0
};

// A neighbour in range is heard at least once within discovery_time(loss, Ts) with probability
// ≥ 1 − kMissProbability: the least k·Ts with loss^k ≤ kMissProbability (Ts without loss).
inline constexpr double kMissProbability = 1e-9;
double discovery_time(double loss, double Ts);
// The least range at which a neighbour coming into range is heard before its message can act,
// with probability ≥ 1 − kMissProbability (docs/robustness.md, "First contact"), m: the
// distance at which a message can act (the delivery filter for governor::message_extent_bound()
// and a closing speed of 2 u_max over the message's age) plus the closing distance 2 u_max of
// the discovery time. Distances are taken as the agent metric measures them (docs/robustness.md:
// with agent_xy_only or agent_z_scale > 1 a neighbour farther away vertically may act).
double least_range(const governor::Model& m, const ChannelConfig& c, double Ts);

// What a channel reads of the swarm at an exchange, indexed by agent. The spans stay valid for
// the call only.
struct ChannelInput {
  const governor::Model* model = nullptr;    // the receivers' governor model (which messages can act)
  std::span<const governor::State> gov;      // each agent's reference v and newest broadcast last_msg
  std::span<const model::QuadState> states;  // each agent's true state (range, delivery filter)
};

class Channel {
 public:
  virtual ~Channel() = default;
  // Forgets everything (messages in flight and inboxes) and sizes the channel for n agents.
  virtual void reset(int n) = 0;
  // Empties the inboxes (messages in flight stay).
  virtual void clear_inboxes() = 0;
  // Delivers every agent's current message at once, as if all had broadcast at `step` with no
  // delay and no loss: the start of governed flight.
  virtual void seed(const ChannelInput& in, std::uint64_t step) = 0;
  // Takes the messages broadcast at governor step `step` (in.gov[i].last_msg) and delivers what
  // arrives for the updates of step + 1.
  virtual void exchange(const ChannelInput& in, std::uint64_t step) = 0;
  // A reference or the model changed since the last delivery (re-arm, new configuration): makes
  // that delivery again for the updates of `step`.
  virtual void redeliver(const ChannelInput& in, std::uint64_t step) = 0;
  // Latest message received by `agent` from each neighbour, sorted by sender, by pointer into the
  // channel's message store: valid until the next call that delivers or resets.
  virtual std::span<const governor::Message* const> inbox(int agent) const = 0;
  // Deliveries made since construction (the inboxes change only when this does).
  virtual std::uint64_t deliveries() const = 0;
  // How often neighbour lists were rebuilt since construction (cost diagnostics).
  virtual std::uint64_t neighbour_list_builds() const { return 0; }
};

// Options of the simulated radio that are not part of a scenario's channel.
struct RadioOptions {
  // Benchmarks only: find neighbours with the naive O(N²) loop instead of the grid (same results).
  bool brute_force_neighbours = false;
  // Benchmarks and tests only: deliver every message within the interaction radius of the pair's
  // mean object extent instead of only those that can act in the receiver's next update.
  bool deliver_all_in_radius = false;
};

// The simulated radio. Each message goes to every receiver within `range` of its sender (true
// positions), `delay` later (whole governor steps), unless lost (a counter-based draw per sender,
// receiver and step, so the same seed gives the same losses whatever the thread count). Each
// receiver keeps the newest message of each neighbour it has heard; the delivery filter leaves
// out of the inbox messages that cannot act in the receiver's next update:
//   spheres: governor::SphereReach (exact), tubes: governor::TubeReach (the capsules' midpoints
//   and reaches); with RadioOptions::deliver_all_in_radius, governor::interaction_radius for the
//   pair's mean object extent.
// On a lossy or range-limited channel a neighbour once heard is remembered: its last message
// ages (and, in the governor, inflates) until a newer one arrives, and enters the inbox when it
// can act at its age; it is forgotten only once out of range and older than max(1 s, 10 timeouts).
class RadioChannel final : public Channel {
 public:
  // Ts: governor period, s; seed: of the loss draws.
  RadioChannel(const ChannelConfig& cfg, double Ts, std::uint64_t seed, RadioOptions opt = {});
  void reset(int n) override;
  void clear_inboxes() override;
  void seed(const ChannelInput& in, std::uint64_t step) override;
  void exchange(const ChannelInput& in, std::uint64_t step) override;
  void redeliver(const ChannelInput& in, std::uint64_t step) override;
  std::span<const governor::Message* const> inbox(int agent) const override { return inbox_[box_][agent]; }
  std::uint64_t deliveries() const override { return deliveries_; }
  std::uint64_t neighbour_list_builds() const override {
    return pos_list_.builds + ref_list_.builds + tube_list_.builds;
  }
  const ChannelConfig& config() const { return cfg_; }
  int delay_steps() const { return delay_steps_; }
  // Messages in flight, inboxes and memory, for Simulation::save() / restore() (snapshot.h). A
  // restore counts as a delivery (deliveries() grows: the inboxes changed). An error when the
  // snapshot is of another agent count or delay, the channel unchanged.
  void save(ChannelSnapshot& out) const;
  Error restore(const ChannelSnapshot& s);

 private:
  // Delivers the messages sent at sent_step (initial: the current ones) for the updates at
  // t_read; t_now is the time of the call (the age at which kept messages expire).
  void deliver(const ChannelInput& in, std::uint64_t sent_step, bool initial, double t_read, double t_now);
  ChannelConfig cfg_;
  double Ts_ = 0.002;
  std::uint64_t seed_ = 1;
  RadioOptions opt_;
  // History of broadcast messages (ring of delay+2 steps: the slot delivered last step is still
  // intact while the next one is delivered) and per-receiver inboxes, which point into the ring
  // or, for messages kept from earlier deliveries, into per-receiver copies. Both are
  // double-buffered (box_ is the current one): a delivery reads the old while writing the new.
  int delay_steps_ = 0;  // channel delay in whole governor steps
  struct InboxKey {
    int sender;    // agent index
    double stamp;  // the message's stamp, s
  };
  std::vector<std::vector<governor::Message>> sent_;             // [slot][agent]
  std::vector<std::vector<InboxKey>> sent_key_;                  // [slot][agent]: sender and stamp of sent_
  std::vector<std::vector<const governor::Message*>> inbox_[2];  // per receiver, sorted by sender
  std::vector<std::vector<InboxKey>> inbox_key_[2];              // sender and stamp of each inbox_ entry (no
                                                                 // pointer chase when merging)
  std::vector<std::vector<governor::Message>> held_[2];          // per receiver: kept copies
  std::vector<std::vector<governor::Message>> mem_[2];           // per receiver, sorted by sender: heard
                                                                 // but unable to act (lossy channels)
  int box_ = 0;                                                  // current buffer of inbox_/held_
  std::uint64_t deliveries_ = 0;                                 // deliveries since construction
  std::uint64_t last_sent_step_ = 0;                             // sent_step of the last delivery
  bool last_initial_ = true;                                     // ... and whether it was an initial one
  std::vector<Vec3> positions_;                                  // true positions of the agents at the delivery
  std::vector<double> extent_;  // how far each agent's broadcast object reaches from it, m
  world::NeighbourGrid grid_;   // builds the neighbour lists
  // Candidates come from lists: with spheres over the references in the agent metric (W·v), where
  // whether a message can act is a distance (governor::SphereReach); with tubes over the newest
  // capsules' midpoints (governor::TubeReach); with deliver_all_in_radius over the positions, at
  // the interaction radius.
  NeighbourList pos_list_, ref_list_, tube_list_;
  std::vector<Vec3> ref_pts_;  // W·v of each agent (sphere delivery)
  // Tube delivery: each agent's newest capsule and the one being delivered (governor::TubeReach),
  // and the newest capsules' midpoints, over which tube_list_ is built.
  std::vector<governor::TubeObject> tube_own_, tube_sent_;
  std::vector<Vec3> tube_pts_;
  std::vector<Vec3> sent_w_;  // W·v of the message being delivered from each agent
};

}  // namespace derg::sim
