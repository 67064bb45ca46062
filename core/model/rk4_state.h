// The integrated part of a multirotor's state and the classical RK4 arithmetic on it, shared by
// the quadrotor's and the hexrotor's integrators (core/model/quadrotor.cpp, hexrotor.cpp;
// docs/theory.md §4.1, §16.1). Internal to core/model.
#pragma once

#include "core/common/types.h"

namespace derg::model {

// Position, velocity, attitude quaternion as (w, x, y, z) (not necessarily unit inside a step),
// body rates and motor thrusts (F: Vec4 for a quadrotor, Motors for the hexrotor); the same
// layout holds a state's time derivative.
template <class F>
struct RigidBodyVec {
  Vec3 p, v;
  Vec4 q;
  Vec3 w;
  F f;
};

// y + h·d, one RK4 stage's argument.
template <class F>
RigidBodyVec<F> axpy(const RigidBodyVec<F>& y, double h, const RigidBodyVec<F>& d) {
  return RigidBodyVec<F>{y.p + h * d.p, y.v + h * d.v, y.q + h * d.q, y.w + h * d.w, y.f + h * d.f};
}

// y0 + dt/6 (k1 + 2 k2 + 2 k3 + k4): the step's end, quaternion not yet normalised.
template <class F>
RigidBodyVec<F> rk4_combine(const RigidBodyVec<F>& y0, double dt, const RigidBodyVec<F>& k1, const RigidBodyVec<F>& k2,
                            const RigidBodyVec<F>& k3, const RigidBodyVec<F>& k4) {
  const double h6 = dt / 6.0;
  return RigidBodyVec<F>{
      y0.p + h6 * (k1.p + 2.0 * k2.p + 2.0 * k3.p + k4.p), y0.v + h6 * (k1.v + 2.0 * k2.v + 2.0 * k3.v + k4.v),
      y0.q + h6 * (k1.q + 2.0 * k2.q + 2.0 * k3.q + k4.q), y0.w + h6 * (k1.w + 2.0 * k2.w + 2.0 * k3.w + k4.w),
      y0.f + h6 * (k1.f + 2.0 * k2.f + 2.0 * k3.f + k4.f)};
}

}  // namespace derg::model
