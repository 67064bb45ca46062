// Internal to core/dds (not installed, not included outside it): the Cyclone entities every derg
// participant has, the QoS of docs/dds.md "Topics and QoS", and the checks of an exchange
// sample, shared by the transport (dds_transport.cpp) and the viewer (swarm_viewer.cpp).
#pragma once

#include "core/dds/dds_transport.h"
#include "core/dds/swarm_run.h"

#include "derg_wire.h"

#include <dds/dds.h>

#include <chrono>
#include <cmath>
#include <cstdint>
#include <string>

namespace derg::dds::detail {

using Clock = std::chrono::steady_clock;

inline std::uint64_t now_ns() {
  return static_cast<std::uint64_t>(
      std::chrono::duration_cast<std::chrono::nanoseconds>(Clock::now().time_since_epoch()).count());
}

inline constexpr const char* kExchangeTopic = "derg_exchange";
inline constexpr const char* kTickTopic = "derg_tick";
inline constexpr const char* kStateTopic = "derg_agent_state";
inline constexpr const char* kTargetTopic = "derg_target";
// History of every reader and writer in lock-step: keep all (kKeepAll). One sample per sender is
// all the protocol has outstanding, but with a bounded history a storm of forged samples under a
// genuine sender's key displaces the genuine one before it is read, and the step never completes
// (docs/dds.md "QoS"); kept, they are read and rejected.
inline constexpr int32_t kKeepAll = 0;
inline constexpr int32_t kLockstepDepth = kKeepAll;
inline constexpr dds_duration_t kPoll = DDS_MSECS(20);

inline std::string dds_error(const char* what, dds_return_t rc) {
  return std::string(what) + " failed: " + dds_strretcode(rc);
}

inline bool finite3(const double* v) { return std::isfinite(v[0]) && std::isfinite(v[1]) && std::isfinite(v[2]); }

// The entities every derg process has: the domain (loopback configuration), a participant, the
// four topics, a waitset.
struct Participant : LoopbackParticipant {
  dds_entity_t exchange = 0, tick = 0, state = 0, target = 0, ws = 0;
  Error open(int domain_id, int participants) {
    if (Error e = LoopbackParticipant::open(domain_id, participants)) return e;
    exchange = dds_create_topic(pp, &derg_wire_Exchange_desc, kExchangeTopic, nullptr, nullptr);
    tick = dds_create_topic(pp, &derg_wire_Tick_desc, kTickTopic, nullptr, nullptr);
    state = dds_create_topic(pp, &derg_wire_AgentState_desc, kStateTopic, nullptr, nullptr);
    target = dds_create_topic(pp, &derg_wire_Target_desc, kTargetTopic, nullptr, nullptr);
    ws = dds_create_waitset(pp);
    for (dds_entity_t e : {exchange, tick, state, target, ws})
      if (e < 0) {
        return Error{dds_error("creating the topics", e)};
      }
    return {};
  }
  // QoS of a reader or writer: reliable or best effort, keep last `depth` (kKeepAll: keep all),
  // volatile. Lock-step uses reliable, keep all everywhere; free-running best effort, keep last 1
  // for the exchange (a radio broadcast: only the newest message of each neighbour matters).
  static dds_qos_t* qos(bool reliable, int32_t depth) {
    dds_qos_t* q = dds_create_qos();
    if (reliable) dds_qset_reliability(q, DDS_RELIABILITY_RELIABLE, DDS_SECS(1));
    else dds_qset_reliability(q, DDS_RELIABILITY_BEST_EFFORT, 0);
    if (depth == kKeepAll) dds_qset_history(q, DDS_HISTORY_KEEP_ALL, 0);
    else dds_qset_history(q, DDS_HISTORY_KEEP_LAST, depth);
    dds_qset_durability(q, DDS_DURABILITY_VOLATILE);
    return q;
  }
  dds_entity_t writer(dds_entity_t topic, bool reliable = true, int32_t depth = kLockstepDepth) {
    dds_qos_t* q = qos(reliable, depth);
    const dds_entity_t w = dds_create_writer(pp, topic, q, nullptr);
    dds_delete_qos(q);
    return w;
  }
  // A reader whose unread samples wake the waitset.
  dds_entity_t reader(dds_entity_t topic, bool reliable = true, int32_t depth = kLockstepDepth) {
    dds_qos_t* q = qos(reliable, depth);
    const dds_entity_t r = dds_create_reader(pp, topic, q, nullptr);
    dds_delete_qos(q);
    if (r < 0) return r;
    const dds_entity_t c = dds_create_readcondition(r, DDS_ANY_STATE);
    if (c < 0) return c;
    const dds_return_t rc = dds_waitset_attach(ws, c, c);
    return rc < 0 ? rc : r;
  }
  void wait(dds_duration_t timeout) const { dds_waitset_wait(ws, nullptr, 0, timeout); }
};

// Takes every available sample of a reader and calls fn(const T&) for each valid one.
template <class T, class Fn>
void take_all(dds_entity_t rd, Fn&& fn) {
  constexpr int kMax = 64;
  for (;;) {
    void* buf[kMax] = {};
    dds_sample_info_t info[kMax];
    const dds_return_t n = dds_take(rd, buf, info, kMax, kMax);
    if (n <= 0) return;
    for (int i = 0; i < n; ++i)
      if (info[i].valid_data) fn(*static_cast<const T*>(buf[i]));
    dds_return_loan(rd, buf, n);
    if (n < kMax) return;
  }
}

inline void put3(double* d, const Vec3& v) {
  d[0] = v.x();
  d[1] = v.y();
  d[2] = v.z();
}
inline Vec3 get3(const double* d) { return Vec3(d[0], d[1], d[2]); }

// Checks an exchange sample's header and fields; the reason it is refused or nullptr.
inline std::uint64_t* refuse_exchange(const derg_wire_Exchange& s, std::uint64_t run, int n, Rejected& rj) {
  if (s.run != run) return &rj.other_run;
  if (s.sender < 0 || s.sender >= n) return &rj.unknown_sender;
  if (s.step == kHello) return nullptr;
  const double* vs[] = {s.v, s.p, s.p0, s.p1, s.gov_v, s.true_p, s.true_v};
  for (const double* v : vs)
    if (!finite3(v)) return &rj.malformed;
  if (!std::isfinite(s.stamp) || s.stamp < 0.0 || !std::isfinite(s.radius) || s.radius < 0.0) return &rj.malformed;
  return nullptr;
}

// A target sample (derg_target) is refused for another run, an agent outside [0, n) or a
// coordinate that is not finite or farther than kMaxTargetCoordinate from the origin.
inline constexpr double kMaxTargetCoordinate = 1e3;  // m, as the GUI's drag bounds
inline std::uint64_t* refuse_target(const derg_wire_Target& s, std::uint64_t run, int n, Rejected& rj) {
  if (s.run != run) return &rj.other_run;
  if (s.agent < 0 || s.agent >= n) return &rj.unknown_sender;
  const double r[3] = {s.x, s.y, s.z};
  if (!finite3(r)) return &rj.malformed;
  for (double c : r)
    if (std::abs(c) > kMaxTargetCoordinate) return &rj.malformed;
  return nullptr;
}

}  // namespace derg::dds::detail
