// Bytes of a step record, field by field (no padding), for bit-for-bit comparisons of runs. The
// wall-time field gov_seconds is left out: it is the one field that is not deterministic
// (docs/architecture.md "Threading and determinism").
#pragma once

#include "core/sim/step_record.h"

#include <cstring>
#include <vector>

namespace derg::test {

class RecordBytes {
 public:
  std::vector<unsigned char> out;
  void add(const sim::StepRecord& r) {
    put(r.t);
    put(r.step);
    put(r.min_separation);
    put(r.min_clearance);
    put(r.violations.size());
    for (const sim::Violation& v : r.violations) {
      put(v.t);
      put(v.a);
      put(v.b);
      put(v.distance);
    }
    for (const sim::AgentRecord& a : r.agents) {
      vec(a.p);
      vec(a.vel);
      put(a.q.w()), put(a.q.x()), put(a.q.y()), put(a.q.z());
      vec(a.w), vec(a.v), vec(a.r), vec(a.f), vec(a.f_cmd);
      put(a.thrust_cmd), put(a.saturated), put(a.landed), put(a.motors_off), put(a.nearest), put(a.nearest_id);
      put(a.wall_clearance), put(a.violation), put(a.stalled), put(a.stalled_for);
      const governor::Diagnostics& g = a.gov;
      for (double d : g.dsm) put(d);
      for (double d : g.dsm_planes) put(d);
      put(g.active), put(g.active_plane), put(g.active_neighbour), put(g.delta);
      for (const Vec3& x : g.nf) vec(x);
      vec(g.rho), put(g.projected), put(g.n_projection), put(g.rho_capped), vec(g.v), vec(g.r), vec(g.r_clamped);
      vec(g.tube_p0), vec(g.tube_p1), put(g.tube_radius), put(g.n_neighbours), put(g.n_stale);
      put(g.min_agent_slack), put(g.floor_ignored), put(g.has_error_state), vec(g.e), vec(g.ed), vec(g.v_prev);
      put(g.n_pred);
      for (int k = 0; k < g.n_pred; ++k) vec(g.pred[static_cast<std::size_t>(k)]);
    }
  }

 private:
  template <class T>
  void put(const T& x) {
    unsigned char b[sizeof(T)];
    std::memcpy(b, &x, sizeof(T));
    out.insert(out.end(), b, b + sizeof(T));
  }
  template <class V>
  void vec(const V& v) {
    for (int k = 0; k < v.size(); ++k) put(static_cast<double>(v[k]));
  }
};

inline std::vector<unsigned char> record_bytes(const sim::StepRecord& r) {
  RecordBytes b;
  b.add(r);
  return b.out;
}

}  // namespace derg::test
