// The simulated radio channel (channel.h).
#include "core/sim/channel.h"

#include "core/common/rng.h"

#include <algorithm>
#include <climits>
#include <cmath>

namespace derg::sim {

namespace {
constexpr std::uint64_t kLossStream = 0x6C6F7373ull;  // "loss": stream of the loss draws
}  // namespace

RadioChannel::RadioChannel(const ChannelConfig& cfg, double Ts, std::uint64_t seed, RadioOptions opt)
    : cfg_(cfg), Ts_(Ts), seed_(seed), opt_(opt) {
  delay_steps_ = static_cast<int>(std::lround(cfg_.delay / Ts_));
}

double discovery_time(double loss, double Ts) {
  if (!(loss > 0.0)) return Ts;
  if (!(loss < 1.0)) return 1e9;
  return Ts * std::ceil(std::log(kMissProbability) / std::log(loss) - 1e-9);
}

double least_range(const governor::Model& m, const ChannelConfig& c, double Ts) {
  governor::SphereReach reach = governor::sphere_reach(m, Ts, true);
  const double u = reach.u_max;
  const double disc = 2.0 * u * std::max(0.0, discovery_time(c.loss, Ts) - governor::kDiscoverTime);
  const double age = std::round(c.delay / Ts) * Ts + 2.0 * Ts;
  const double ext = governor::message_extent_bound(m);
  if (!reach.exact) return governor::interaction_radius(m, ext + 2.0 * u * age, age) + disc;
  // Spheres: the references within reach(age) + disc, the positions within S of them.
  return reach.reach(age) + disc + ext;
}

void RadioChannel::reset(int n) {
  const auto un = static_cast<std::size_t>(n);
  // A ring of delay + 2 steps of broadcasts, and one inbox per receiver.
  sent_.assign(static_cast<std::size_t>(delay_steps_) + 2, std::vector<governor::Message>(un));
  sent_key_.assign(sent_.size(), std::vector<InboxKey>(un, InboxKey{-1, -1.0}));
  for (int b = 0; b < 2; ++b) {
    inbox_[b].assign(un, {});
    inbox_key_[b].assign(un, {});
    held_[b].assign(un, {});
    mem_[b].assign(un, {});
  }
  box_ = 0;
  ++deliveries_;  // the inboxes changed
  positions_.resize(un);
  // Agents moved: the lists are rebuilt at their first use.
  pos_list_.radius = ref_list_.radius = tube_list_.radius = -1.0;
}

void RadioChannel::clear_inboxes() {
  for (int b = 0; b < 2; ++b) {
    for (auto& box : inbox_[b]) box.clear();
    for (auto& box : inbox_key_[b]) box.clear();
    for (auto& box : held_[b]) box.clear();
    for (auto& box : mem_[b]) box.clear();
  }
}

void RadioChannel::seed(const ChannelInput& in, std::uint64_t step) {
  const double t = static_cast<double>(step) * Ts_;
  deliver(in, step, /*initial=*/true, t, t);
}

void RadioChannel::exchange(const ChannelInput& in, std::uint64_t step) {
  const std::size_t slots = sent_.size();
  const std::size_t k = static_cast<std::size_t>(step);
  // Broadcast this step's messages into the ring.
  std::vector<governor::Message>& now = sent_[k % slots];
  std::vector<InboxKey>& now_key = sent_key_[k % slots];
  const int n = static_cast<int>(in.gov.size());
#pragma omp parallel for schedule(static) if (n > kParallelMin)
  for (int i = 0; i < n; ++i) {
    now[i] = in.gov[i].last_msg;
    now_key[i] = InboxKey{now[i].sender, now[i].stamp};
  }
  // Deliver the messages sent delay steps ago (visible to the governors from the next step).
  const std::size_t d = static_cast<std::size_t>(delay_steps_);
  if (k >= d) deliver(in, k - d, false, static_cast<double>(step + 1) * Ts_, static_cast<double>(step) * Ts_);
}

void RadioChannel::redeliver(const ChannelInput& in, std::uint64_t step) {
  const double t = static_cast<double>(step) * Ts_;
  deliver(in, last_sent_step_, last_initial_, t, t);
}

void RadioChannel::deliver(const ChannelInput& in, std::uint64_t sent_step, bool initial, double t_read, double t_now) {
  const int n = static_cast<int>(in.gov.size());
  const governor::Message* msgs = initial ? nullptr : sent_[sent_step % sent_.size()].data();
  const InboxKey* keys = initial ? nullptr : sent_key_[sent_step % sent_.size()].data();
  last_sent_step_ = sent_step;
  last_initial_ = initial;
  // Sender and stamp of j's message being delivered, from the compact key array.
  auto key_of = [&](int j) {
    return initial ? InboxKey{in.gov[j].last_msg.sender, in.gov[j].last_msg.stamp} : keys[j];
  };
  const double expire = std::max(1.0, 10.0 * cfg_.timeout);
  const double loss = cfg_.loss;
  const double range2 = cfg_.range * cfg_.range;
  const bool lossy = loss > 0.0 || cfg_.range < 1e8;  // a neighbour may be heard late
  const bool brute = opt_.brute_force_neighbours;
  governor::SphereReach reach = governor::sphere_reach(*in.model, Ts_, lossy);
  reach.exact = reach.exact && !opt_.deliver_all_in_radius;
  // Tubes: the filter of governor::TubeReach; with deliver_all_in_radius (either protocol) every
  // message within the interaction radius of the pair's mean extent is delivered.
  governor::TubeReach treach = governor::tube_reach(*in.model, Ts_, lossy);
  const bool tube_exact = treach.exact && !opt_.deliver_all_in_radius;
  // Age of a delivered tube message: the channel delay plus the steps of the exchange.
  const double tube_age = cfg_.delay + 2.0 * Ts_;
  // First contact: a neighbour in range is heard within discovery_time() with probability
  // ≥ 1 − 1e-9; the governor allows governor::kDiscoverTime for that, the filter widens by the
  // closing distance of the rest (docs/robustness.md, "First contact").
  const double disc =
      lossy ? 2.0 * reach.u_max * std::max(0.0, discovery_time(loss, Ts_) - governor::kDiscoverTime) : 0.0;
  reach.base += disc;
  treach.base += disc;
  double radius = 0.0, r_base = 0.0, r_slope = 0.0;
  if (reach.exact) {
    // Spheres: j's message can act in i's next update iff ‖W(v_j,sent − v_i)‖ ≤ reach(age), with
    // v_i the reference i has now (its next update starts from it). Candidates come from a list
    // over the current references W·v; a sender's delivered reference is at most shift_max from
    // its current one.
    // Adaptive spheres: the largest broadcast radius (grown as SphereReach grows it) bounds every
    // pair's reach, which grows with the radii and the age.
    double shift_max = 0.0, age_max = 0.0, r_max = 0.0;
    ref_pts_.resize(n);
    sent_w_.resize(n);
#pragma omp parallel for schedule(static) reduction(max : shift_max, age_max, r_max) if (n > kParallelMin)
    for (int j = 0; j < n; ++j) {
      ref_pts_[j] = reach.metric.cwiseProduct(in.gov[j].v);
      sent_w_[j] = reach.metric.cwiseProduct(initial ? in.gov[j].last_msg.v : msgs[j].v);
      shift_max = std::max(shift_max, (sent_w_[j] - ref_pts_[j]).norm());
      r_max = std::max({r_max, in.gov[j].last_msg.radius, initial ? in.gov[j].last_msg.radius : msgs[j].radius});
      const InboxKey kj = key_of(j);
      if (kj.sender >= 0) age_max = std::max(age_max, t_read - kj.stamp);
      positions_[j] = in.states[j].p;
    }
    radius = (reach.adaptive && r_max >= 0.0 ? reach.reach(age_max, r_max, r_max) : reach.reach(age_max)) + shift_max;
    if (!brute) ref_list_.ensure(ref_pts_, radius, grid_);
  } else if (tube_exact) {
    // Tubes: j's message can act in i's next update only if its capsule's midpoint lies within
    // TubeReach::reach of the midpoint of i's newest capsule (W-space). Candidates come from a
    // list over the newest midpoints; a sender's delivered one is at most shift_max from its newest.
    double shift_max = 0.0, age_max = 0.0, reach_max = 0.0;
    tube_own_.resize(n);
    tube_sent_.resize(n);
    tube_pts_.resize(n);
#pragma omp parallel for schedule(static) reduction(max : shift_max, age_max, reach_max) if (n > kParallelMin)
    for (int j = 0; j < n; ++j) {
      tube_own_[j] = treach.object(in.gov[j].last_msg);
      tube_sent_[j] = initial ? tube_own_[j] : treach.object(msgs[j]);
      tube_pts_[j] = tube_own_[j].c;
      shift_max = std::max(shift_max, (tube_sent_[j].c - tube_own_[j].c).norm());
      reach_max = std::max({reach_max, tube_own_[j].reach, tube_sent_[j].reach});
      const InboxKey kj = key_of(j);
      if (kj.sender >= 0) age_max = std::max(age_max, t_read - kj.stamp);
      positions_[j] = in.states[j].p;
    }
    radius = treach.base + 2.0 * reach_max + treach.rate * std::max(0.0, age_max) + shift_max;
    if (!brute) tube_list_.ensure(tube_pts_, radius, grid_);
  } else {
    // Tubes: each agent's object extent (its own newest and the one being delivered), plus how
    // far it may have moved since it broadcast (delay + a step). A pair is delivered when within
    // the governor's interaction radius for the mean of the two extents; the list uses the
    // largest.
    double ext_max = 0.0;
    extent_.resize(n);
    // Without delay the message delivered is the newest one (one extent to compute).
    const bool same = initial || delay_steps_ == 0;
#pragma omp parallel for schedule(static) reduction(max : ext_max) if (n > kParallelMin)
    for (int j = 0; j < n; ++j) {
      double e = governor::message_extent(in.gov[j].last_msg);
      if (!same) e = std::max(e, governor::message_extent(msgs[j]));
      extent_[j] = e + in.states[j].v.norm() * tube_age;
      ext_max = std::max(ext_max, extent_[j]);
      positions_[j] = in.states[j].p;
    }
    radius = std::min(cfg_.range, governor::interaction_radius(*in.model, ext_max, tube_age) + disc);
    r_base = governor::interaction_radius(*in.model, 0.0, tube_age) + disc;
    r_slope = (radius - r_base) / std::max(ext_max, 1e-12);  // radius grows linearly in the extent
    if (!brute) pos_list_.ensure(positions_, radius, grid_);
  }
  const int nb = box_ ^ 1;  // the buffer this delivery writes
  // A complete channel (no loss, unlimited range; an agent whose position is not finite counts as
  // in range): the merge below keeps nothing from the old inbox.
  const bool complete = !initial && !lossy;
#pragma omp parallel for schedule(static) if (n > kParallelMin)
  for (int i = 0; i < n; ++i) {
    // This step's deliveries, sorted by sender, merged with the inbox (also sorted by sender):
    // the newest message of each neighbour is kept (a queue of one), O(k) for k neighbours.
    thread_local std::vector<int> heard;
    thread_local std::vector<std::size_t> kept;  // entries of out to copy into held_
    heard.clear();
    std::vector<const governor::Message*>& out = inbox_[nb][i];
    std::vector<InboxKey>& out_key = inbox_key_[nb][i];
    out.clear();
    out_key.clear();
    // A complete channel fills the new inbox at once (see below); otherwise `heard` is merged.
    auto hear = [&](int j) {
      if (complete) {
        out.push_back(&msgs[j]);
        out_key.push_back(keys[j]);
      } else {
        heard.push_back(j);
      }
    };
    // Sender j's message of sent_step is lost on its way to receiver rcv (counter-based draw).
    auto lost = [&](int j, int rcv) {
      return loss > 0.0 &&
             u01(hash_u64(seed_, kLossStream, static_cast<std::uint64_t>(j) * 0x100000001ull + rcv, sent_step)) < loss;
    };
    // ... or reaches it: within range and not lost.
    auto not_lost = [&](int j, int rcv) {
      return (positions_[j] - positions_[rcv]).squaredNorm() <= range2 && !lost(j, rcv);
    };
    if (reach.exact) {
      for_each_neighbour(brute, ref_list_.start, ref_list_.idx, ref_pts_, i, radius, [&](int j) {
        const InboxKey kj = key_of(j);
        if (kj.sender < 0 || !reach.can_act(ref_pts_[i], sent_w_[j], t_read - kj.stamp, in.gov[i].last_msg.radius,
                                            initial ? in.gov[j].last_msg.radius : msgs[j].radius))
          return;
        if ((positions_[j] - positions_[i]).squaredNorm() > range2) return;
        if (!initial && lost(j, i)) return;
        hear(j);
      });
    } else if (tube_exact) {
      for_each_neighbour(brute, tube_list_.start, tube_list_.idx, tube_pts_, i, radius, [&](int j) {
        const InboxKey kj = key_of(j);
        if (kj.sender < 0 || !treach.can_act(tube_own_[i], tube_sent_[j], t_read - kj.stamp)) return;
        if ((positions_[j] - positions_[i]).squaredNorm() > range2) return;
        if (!initial && lost(j, i)) return;
        hear(j);
      });
    } else {
      for_each_neighbour(brute, pos_list_.start, pos_list_.idx, positions_, i, radius, [&](int j) {
        // Distance first (positions and extents are compact; the message is read only if near).
        const double pair_r = std::min(cfg_.range, r_base + r_slope * 0.5 * (extent_[i] + extent_[j]));
        if ((positions_[j] - positions_[i]).squaredNorm() > pair_r * pair_r) return;
        if (key_of(j).sender < 0) return;
        if (!initial && lost(j, i)) return;
        hear(j);
      });
    }
    // heard is sorted by sender (the neighbour loop visits increasing indices).
    // Merge into the other buffer: fresh messages by pointer into the ring slot being delivered;
    // kept ones (not heard this step, or newer than the delivery) copied into this receiver's
    // held_ buffer, whose old copies and the ring slot delivered last step are still intact.
    const std::vector<const governor::Message*>& box = inbox_[box_][i];
    const std::vector<InboxKey>& box_key = inbox_key_[box_][i];
    kept.clear();
    if (complete) {
      // Nothing lost and everyone in range: every old message is either replaced by a newer one
      // or dropped (see below), so the inbox is exactly what was heard; no merge, no copies.
      held_[nb][i].clear();
      mem_[nb][i].clear();
      continue;
    }
    // Memory (§ "First contact" of docs/robustness.md): the newest message heard from every
    // neighbour that is not in the inbox because it cannot act now. An entry moves to the inbox
    // once it can act at its age (its inflation grows with the age), so a neighbour whose
    // messages are lost stays visible and turns stale instead of vanishing; it is forgotten only
    // when its sender is out of range and the message older than `expire`.
    const std::vector<governor::Message>& mem = mem_[box_][i];
    std::vector<governor::Message>& mem_out = mem_[nb][i];
    mem_out.clear();
    // Whether a message not heard this step can act in i's next update: the delivery filter for
    // its own age (spheres: the reach; otherwise the interaction radius of the pair, without the
    // range, since it was heard before). A non-finite position counts as near.
    auto can_act = [&](int j, const governor::Message& m) {
      const double age = t_read - m.stamp;
      if (reach.exact)
        return reach.can_act(ref_pts_[i], reach.metric.cwiseProduct(m.v), age, in.gov[i].last_msg.radius, m.radius);
      if (tube_exact) return treach.can_act(tube_own_[i], treach.object(m), age);
      const double ext_j = governor::message_extent(m) + in.states[j].v.norm() * std::max(0.0, age);
      const double r =
          governor::interaction_radius(*in.model, 0.5 * (extent_[i] + ext_j), std::max(tube_age, age)) + disc;
      return !((positions_[j] - positions_[i]).squaredNorm() > r * r);
    };
    std::size_t a = 0, h = 0, k = 0;
    while (a < box.size() || h < heard.size() || k < mem.size()) {
      const int sa = a < box.size() ? box_key[a].sender : INT32_MAX;
      const int sh = h < heard.size() ? heard[h] : INT32_MAX;
      const int sm = k < mem.size() ? mem[k].sender : INT32_MAX;
      const int s = std::min({sa, sh, sm});
      // The last message known from s (inbox or memory; never both), if any.
      const governor::Message* old = sa == s ? box[a] : sm == s ? &mem[k] : nullptr;
      const double old_stamp = sa == s ? box_key[a].stamp : sm == s ? mem[k].stamp : -1.0;
      if (sh == s) {
        const governor::Message* m = initial ? &in.gov[s].last_msg : &msgs[s];
        const double stamp = key_of(s).stamp;
        const bool newer = !old || stamp >= old_stamp;
        if (initial || !newer) kept.push_back(out.size());
        out.push_back(newer ? m : old);
        out_key.push_back(newer ? InboxKey{s, stamp} : InboxKey{s, old_stamp});
      } else {
        // Not heard this step as a message that can act. If the fresh message reached i but the
        // filter left it out, it is the newest known; otherwise the old one ages.
        const governor::Message* m = old;
        double stamp = old_stamp;
        if (!initial && key_of(s).sender >= 0 && key_of(s).stamp >= old_stamp && not_lost(s, i)) {
          m = &msgs[s];
          stamp = key_of(s).stamp;
        }
        const bool in_range = !((positions_[s] - positions_[i]).squaredNorm() > range2);
        if (in_range || t_now - stamp <= expire) {
          if (can_act(s, *m)) {
            kept.push_back(out.size());
            out.push_back(m);
            out_key.push_back(InboxKey{s, stamp});
          } else {
            mem_out.push_back(*m);
          }
        }
      }
      a += sa == s;
      h += sh == s;
      k += sm == s;
    }
    std::vector<governor::Message>& copies = held_[nb][i];
    copies.resize(kept.size());
    for (std::size_t c = 0; c < kept.size(); ++c) {
      copies[c] = *out[kept[c]];
      out[kept[c]] = &copies[c];
    }
  }
  box_ = nb;
  ++deliveries_;
}

}  // namespace derg::sim
