// Placeholder governor used only until the governor work lands: attraction field at speed
// kappa, Δ = kappa. Replaced wholesale by the D-ERG implementation.
#include "core/governor/governor.h"

namespace derg::governor {

class Model {
 public:
  GovernorConfig cfg;
};

void ModelDeleter::operator()(Model* m) const { delete m; }

ModelPtr make_model(const GovernorConfig& cfg, const world::World&, const model::CrazyflieParams&,
                    const control::LeeGains&, double, std::string& error) {
  error.clear();
  ModelPtr m(new Model);
  m->cfg = cfg;
  return m;
}

void reset(const Model&, State& st, const Vec3& p0) {
  st.v = p0;
  st.started = true;
}

void update(const Model& m, State& st, const Input& in, Diagnostics* diag) {
  const Vec3 d = in.r - st.v;
  const Vec3 rho = d / std::max(d.norm(), 0.05);
  st.v += in.Ts * m.cfg.kappa * rho;
  st.last_msg = Message{in.id, in.t, st.v, in.x->p, st.v, st.v, 0.0};
  if (diag) {
    diag->delta = m.cfg.kappa;
    diag->rho = rho;
    diag->v = st.v;
    diag->r = in.r;
  }
}

double interaction_radius(const Model&) { return 2.0; }

}  // namespace derg::governor
