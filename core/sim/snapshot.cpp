// Saving and restoring the simulation's and the radio channel's state (snapshot.h,
// docs/history.md).
#include "core/sim/snapshot.h"

#include "core/sim/channel.h"
#include "core/sim/simulation.h"

#include <functional>
#include <stdexcept>

namespace derg::sim {

namespace {
template <class T>
std::size_t vec_bytes(const std::vector<T>& v) {
  return v.capacity() * sizeof(T);
}
}  // namespace

std::size_t ChannelSnapshot::bytes() const {
  return sizeof(*this) + vec_bytes(sent) + vec_bytes(sent_sender) + vec_bytes(sent_stamp) + vec_bytes(inbox_start) +
         vec_bytes(inbox_code) + vec_bytes(inbox_sender) + vec_bytes(inbox_stamp) + vec_bytes(held_start) +
         vec_bytes(held) + vec_bytes(mem_start) + vec_bytes(mem);
}

std::size_t SimSnapshot::bytes() const {
  const std::size_t n = states.size();
  // FlightModes holds a mode byte, a landing point and a touch-down height per agent.
  const std::size_t modes_bytes = n * (sizeof(std::uint8_t) + sizeof(Vec3) + sizeof(double));
  return sizeof(*this) - sizeof(channel) + vec_bytes(states) + vec_bytes(targets) + vec_bytes(gov) +
         vec_bytes(floor_cleared) + modes_bytes + vec_bytes(stall_target) + vec_bytes(stall_best) +
         vec_bytes(stall_since) + vec_bytes(candidates) + vec_bytes(record.agents) + vec_bytes(record.violations) +
         vec_bytes(record.movers) + vec_bytes(mover_p1) + vec_bytes(mover_goal) + vec_bytes(hand_vel) +
         vec_bytes(hand_on) + channel.bytes();
}

void RadioChannel::save(ChannelSnapshot& o) const {
  const std::size_t slots = sent_.size();
  const std::size_t n = slots > 0 ? sent_[0].size() : 0;
  o.agents = static_cast<int>(n);
  o.sent.resize(slots * n);
  o.sent_sender.resize(slots * n);
  o.sent_stamp.resize(slots * n);
  for (std::size_t s = 0; s < slots; ++s)
    for (std::size_t i = 0; i < n; ++i) {
      o.sent[s * n + i] = sent_[s][i];
      o.sent_sender[s * n + i] = sent_key_[s][i].sender;
      o.sent_stamp[s * n + i] = sent_key_[s][i].stamp;
    }
  o.inbox_start.resize(n + 1);
  o.held_start.resize(n + 1);
  o.mem_start.resize(n + 1);
  o.inbox_code.clear();
  o.inbox_sender.clear();
  o.inbox_stamp.clear();
  o.held.clear();
  o.mem.clear();
  const std::less<const governor::Message*> before;
  for (std::size_t i = 0; i < n; ++i) {
    o.inbox_start[i] = o.inbox_code.size();
    o.held_start[i] = o.held.size();
    o.mem_start[i] = o.mem.size();
    const std::vector<governor::Message>& held = held_[box_][i];
    const auto& box = inbox_[box_][i];
    const auto& keys = inbox_key_[box_][i];
    for (std::size_t k = 0; k < box.size(); ++k) {
      const governor::Message* p = box[k];
      std::int64_t code = INT64_MIN;
      // Every inbox entry points into a ring slot or into its receiver's kept copies (deliver()).
      for (std::size_t s = 0; s < slots && code == INT64_MIN; ++s) {
        const governor::Message* b = sent_[s].data();
        if (!before(p, b) && before(p, b + n)) code = static_cast<std::int64_t>(s * n) + (p - b);
      }
      if (code == INT64_MIN && !held.empty() && !before(p, held.data()) && before(p, held.data() + held.size()))
        code = -(p - held.data()) - 1;
      if (code == INT64_MIN) throw std::logic_error("RadioChannel::save: an inbox entry points outside the channel");
      o.inbox_code.push_back(code);
      o.inbox_sender.push_back(keys[k].sender);
      o.inbox_stamp.push_back(keys[k].stamp);
    }
    o.held.insert(o.held.end(), held.begin(), held.end());
    o.mem.insert(o.mem.end(), mem_[box_][i].begin(), mem_[box_][i].end());
  }
  o.inbox_start[n] = o.inbox_code.size();
  o.held_start[n] = o.held.size();
  o.mem_start[n] = o.mem.size();
  o.last_sent_step = last_sent_step_;
  o.last_initial = last_initial_;
}

Error RadioChannel::restore(const ChannelSnapshot& s) {
  const std::size_t slots = sent_.size();
  const std::size_t n = slots > 0 ? sent_[0].size() : 0;
  if (s.agents != static_cast<int>(n) || s.sent.size() != slots * n || s.inbox_start.size() != n + 1 ||
      s.held_start.size() != n + 1 || s.mem_start.size() != n + 1) {
    return Error{"channel snapshot of " + std::to_string(s.agents) + " agents and " +
                 std::to_string(n > 0 ? s.sent.size() / n : 0) + " ring slots does not fit a channel of " +
                 std::to_string(n) + " agents and " + std::to_string(slots) + " slots"};
  }
  for (std::size_t k = 0; k < s.inbox_code.size(); ++k) {
    const std::int64_t c = s.inbox_code[k];
    if (c >= static_cast<std::int64_t>(slots * n) || (c < 0 && static_cast<std::size_t>(-c - 1) >= s.held.size())) {
      return Error{"channel snapshot: inbox entry " + std::to_string(k) + " points nowhere"};
    }
  }
  for (std::size_t sl = 0; sl < slots; ++sl)
    for (std::size_t i = 0; i < n; ++i) {
      sent_[sl][i] = s.sent[sl * n + i];
      sent_key_[sl][i] = InboxKey{s.sent_sender[sl * n + i], s.sent_stamp[sl * n + i]};
    }
  for (std::size_t i = 0; i < n; ++i) {
    std::vector<governor::Message>& held = held_[box_][i];
    held.assign(s.held.begin() + static_cast<std::ptrdiff_t>(s.held_start[i]),
                s.held.begin() + static_cast<std::ptrdiff_t>(s.held_start[i + 1]));
    mem_[box_][i].assign(s.mem.begin() + static_cast<std::ptrdiff_t>(s.mem_start[i]),
                         s.mem.begin() + static_cast<std::ptrdiff_t>(s.mem_start[i + 1]));
    auto& box = inbox_[box_][i];
    auto& keys = inbox_key_[box_][i];
    box.clear();
    keys.clear();
    for (std::size_t k = s.inbox_start[i]; k < s.inbox_start[i + 1]; ++k) {
      const std::int64_t c = s.inbox_code[k];
      const auto held_index = static_cast<std::size_t>(-c - 1);
      if (c < 0 && held_index >= held.size()) {
        return Error{
            "channel snapshot: inbox entry " + std::to_string(k) +
            " points past its receiver's copies"};  // (only a hand-made snapshot gets here; the channel is then partly restored)
      }
      box.push_back(c >= 0 ? &sent_[static_cast<std::size_t>(c) / n][static_cast<std::size_t>(c) % n]
                           : &held[held_index]);
      keys.push_back(InboxKey{s.inbox_sender[k], s.inbox_stamp[k]});
    }
  }
  last_sent_step_ = s.last_sent_step;
  last_initial_ = s.last_initial;
  ++deliveries_;                               // the inboxes changed
  pos_list_.radius = ref_list_.radius = -1.0;  // caches: rebuilt at their next use
  return {};
}

void Simulation::save(SimSnapshot& o) const {
  o.step_count = step_count_;
  o.governor = cfg_.governor;
  o.model = gov_model_;
  o.use_governor = cfg_.use_governor;
  o.redeliver = redeliver_;
  o.states = states_;
  o.targets = targets_;
  o.gov = gov_;
  o.floor_cleared = floor_cleared_;
  o.modes = modes_;
  o.stall_target = stall_target_;
  o.stall_best = stall_best_;
  o.stall_since = stall_since_;
  o.candidates = candidates_;
  o.record.t = record_.t;
  o.record.step = record_.step;
  o.record.agents = record_.agents;
  o.record.violations = record_.violations;
  o.record.min_separation = record_.min_separation;
  o.record.min_clearance = record_.min_clearance;
  o.record.movers = record_.movers;
  o.record.movers_exceeding = record_.movers_exceeding;
  o.record.movers_cornered = record_.movers_cornered;
  o.record.min_mover_clearance = record_.min_mover_clearance;
  o.violations_total = violations_total_;
  o.mover_p1 = mover_p1_;
  o.mover_goal = mover_goal_;
  o.hand_vel = hand_vel_;
  o.hand_on = hand_on_;
  o.mover_exceeded_total = mover_exceeded_total_;
  o.mover_cornered_total = mover_cornered_total_;
  channel_.save(o.channel);
}

Error Simulation::restore(const SimSnapshot& s) {
  const std::size_t n = states_.size();
  const std::size_t slots = static_cast<std::size_t>(channel_.delay_steps()) + 2;
  if (s.states.size() != n || s.targets.size() != n || s.gov.size() != n || s.record.agents.size() != n ||
      s.floor_cleared.size() != n || s.stall_target.size() != n || !s.model) {
    return Error{"snapshot of " + std::to_string(s.states.size()) + " agents does not fit a simulation of " +
                 std::to_string(n)};
  }
  if (s.mover_p1.size() != mover_p1_.size() || s.mover_goal.size() != mover_goal_.size() ||
      s.hand_vel.size() != hand_vel_.size() || s.hand_on.size() != n) {
    return Error{"snapshot of " + std::to_string(s.mover_p1.size()) + " movers does not fit a simulation of " +
                 std::to_string(mover_p1_.size())};
  }
  if (s.channel.agents != static_cast<int>(n) || s.channel.sent.size() != slots * n) {
    return Error{"snapshot of another channel (delay or agent count) than this simulation's"};
  }
  if (Error e = channel_.restore(s.channel)) return e;
  step_count_ = s.step_count;
  cfg_.governor = s.governor;
  gov_model_ = s.model;
  cfg_.use_governor = s.use_governor;
  redeliver_ = s.redeliver;
  states_ = s.states;
  targets_ = s.targets;
  gov_ = s.gov;
  floor_cleared_ = s.floor_cleared;
  modes_ = s.modes;
  stall_target_ = s.stall_target;
  stall_best_ = s.stall_best;
  stall_since_ = s.stall_since;
  candidates_ = s.candidates;
  record_ = s.record;
  violations_total_ = s.violations_total;
  mover_p1_ = s.mover_p1;
  mover_goal_ = s.mover_goal;
  hand_vel_ = s.hand_vel;
  hand_on_ = s.hand_on;
  rebuild_hand_index();
  mover_exceeded_total_ = s.mover_exceeded_total;
  mover_cornered_total_ = s.mover_cornered_total;
  pos_list_.radius = -1.0;  // cache: rebuilt at its next use
  return {};
}

}  // namespace derg::sim
