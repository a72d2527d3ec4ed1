// One leg's points and their derivatives, by hand.
//
// The same chain as leg_model.h's Hip / Knee / Ankle / FootDirection on
// doubles, with the derivative of every point with respect to the chain's
// variables ("slots"): mid-hip (5), thigh and knee angles (2), with feet the
// toe and heel angles (2), the leg frame's three angles (heading, psi,
// tilt), and the globals it uses (half width, scale, thigh ratio; with
// feet toe length, heel length and the side's toe-out). The cost functions
// map the slots to their parameter blocks. Checked against Ceres's
// autodiff of the templated model (tests/unit/reconstruct).
#pragma once

#include <Eigen/Core>
#include <array>
#include <cmath>
#include <cstdint>

#include "leg_model.h"

namespace gaitlift::reconstruct::model {

constexpr uint32_t Bit(int i) { return 1u << i; }
constexpr uint32_t All(int n) { return (1u << n) - 1u; }
// The window entries one leg's frame depends on.
constexpr uint32_t LegWindowEntries(int side) {
  return Bit(kHeading) | Bit(kTiltLeft + side) | Bit(kYawLeft + side);
}
// The globals a leg's hip, knee and ankle depend on (the sway through the tilt).
constexpr uint32_t kLegGlobals = Bit(kHalfWidth) | Bit(kScale) | Bit(kThighRatio) | Bit(kSway);

// A derivative with respect to entry c of a heading window at interpolation
// weight `weight` (WindowAngles), from those with respect to the frame's
// angles: heading = (1-w) a_h + w b_h, psi = heading + (1-w) a_yaw + w b_yaw,
// tilt likewise.
inline double WindowDerivative(int c, double weight, int side, double d_heading, double d_psi, double d_tilt) {
  if (c == kHeading) return weight * (d_heading + d_psi);
  if (c == kYawLeft + side) return weight * d_psi;
  if (c == kTiltLeft + side) return weight * d_tilt;
  return 0.0;
}

template <bool kFeet>
struct LegChain {
  // Slots.
  static constexpr int kMid = 0, kAlpha = 5, kBeta = 6, kToe = 7, kHeel = 8;
  static constexpr int kAngles = kFeet ? 9 : 7;  // heading, psi, tilt
  static constexpr int kGlob = kAngles + 3;      // half width, scale, thigh ratio[, toe length, heel length, toe-out]
  static constexpr int kDims = kGlob + (kFeet ? 6 : 3);
  static constexpr int kPoints = kFeet ? 5 : 3;
  using Jac = Eigen::Matrix<double, 3, kDims>;

  std::array<Eigen::Vector3d, kPoints> p;  // hip, knee, ankle[, toe, heel]
  std::array<Jac, kPoints> d;

  // toe / heel are ignored without feet.
  void Compute(const double* mid, const double* leg, double toe, double heel, double heading, double psi, double tilt,
               const double* glob, int side) {
    using Eigen::Vector3d;
    const double out = side == 0 ? 1.0 : -1.0;
    const double sp = std::sin(psi), cp = std::cos(psi);
    const Vector3d fwd(sp, 0, cp), left(cp, 0, -sp);
    const double pel = heading + mid[kPelvisYaw], roll = mid[kPelvisRoll];
    const double sP = std::sin(pel), cP = std::cos(pel), sr = std::sin(roll), cr = std::cos(roll);
    const Vector3d pl(cP * cr, sr, -sP * cr);
    const Vector3d dpl_dP(-sP * cr, 0, -cP * cr), dpl_dr(-cP * sr, cr, sP * sr);
    const double st = std::sin(tilt), ct = std::cos(tilt);
    const Vector3d down = Vector3d(0, -ct, 0) + left * (out * st);
    const Vector3d ddown_dpsi = -fwd * (out * st);
    const Vector3d ddown_dt = Vector3d(0, st, 0) + left * (out * ct);
    const int kHead = kAngles, kPsi = kAngles + 1, kTilt = kAngles + 2;
    const int kH = kGlob, kS = kGlob + 1, kR = kGlob + 2;

    // Hip.
    const double hw = out * glob[kHalfWidth];
    p[0] = Vector3d(mid[0], mid[1], mid[2]) + pl * hw;
    Jac& dh = d[0];
    dh.setZero();
    dh.template block<3, 3>(0, kMid).setIdentity();
    dh.col(kMid + kPelvisYaw) = dpl_dP * hw;
    dh.col(kHead) = dpl_dP * hw;
    dh.col(kMid + kPelvisRoll) = dpl_dr * hw;
    dh.col(kH) = pl * out;

    // A unit vector at angle a in the leg plane and its derivatives.
    struct Along {
      Vector3d v, da, dpsi, dt;
    };
    auto along = [&](double a) {
      const double sa = std::sin(a), ca = std::cos(a);
      return Along{down * ca + fwd * sa, -down * sa + fwd * ca, ddown_dpsi * ca + left * sa, ddown_dt * ca};
    };
    const double s = glob[kScale], r = glob[kThighRatio];
    const double l1 = s * r, l2 = s * (1 - r);

    // Knee = hip + A(alpha) l1.
    const Along a1 = along(leg[0]);
    p[1] = p[0] + a1.v * l1;
    d[1] = dh;
    d[1].col(kAlpha) += a1.da * l1;
    d[1].col(kPsi) += a1.dpsi * l1;
    d[1].col(kTilt) += a1.dt * l1;
    d[1].col(kS) += a1.v * r;
    d[1].col(kR) += a1.v * s;

    // Ankle = knee + A(alpha - beta) l2.
    const Along a2 = along(leg[0] - leg[1]);
    p[2] = p[1] + a2.v * l2;
    d[2] = d[1];
    d[2].col(kAlpha) += a2.da * l2;
    d[2].col(kBeta) -= a2.da * l2;
    d[2].col(kPsi) += a2.dpsi * l2;
    d[2].col(kTilt) += a2.dt * l2;
    d[2].col(kS) += a2.v * (1 - r);
    d[2].col(kR) -= a2.v * s;

    if constexpr (kFeet) {
      const int kToeLen = kGlob + 3, kHeelLen = kGlob + 4, kToeOut = kGlob + 5;
      const double o = glob[kToeOutLeft + side], so = std::sin(o), co = std::cos(o);
      const Vector3d ahead = fwd * co + left * (out * so);  // Forwards, turned out.
      const Vector3d dahead_dpsi = left * co - fwd * (out * so);
      const Vector3d dahead_do = -fwd * so + left * (out * co);
      auto foot = [&](double phi, double length, int k, int phi_slot, int length_slot) {
        const double sf = std::sin(phi), cf = std::cos(phi);
        const Vector3d dir = down * cf + ahead * sf;
        p[k] = p[2] + dir * length;
        d[k] = d[2];
        d[k].col(phi_slot) += (-down * sf + ahead * cf) * length;
        d[k].col(kPsi) += (ddown_dpsi * cf + dahead_dpsi * sf) * length;
        d[k].col(kTilt) += ddown_dt * cf * length;
        d[k].col(kToeOut) += dahead_do * sf * length;
        d[k].col(length_slot) += dir;
      };
      foot(toe, glob[kToeLength], 3, kToe, kToeLen);
      foot(heel, glob[kHeelLength], 4, kHeel, kHeelLen);
    }
  }
};

// The residual of one observed point (Pinhole::Residual then CauchyScale)
// and its derivative with respect to the point.
inline void ProjectRobust(const Pinhole& cam, const Eigen::Vector3d& p, double u, double v, double inv_sigma,
                          double cauchy_c2, double* r, Eigen::Matrix<double, 2, 3>* dr_dp) {
  const Eigen::Vector3d c = cam.R * p + cam.t;
  const bool clamped = !(c[2] > 1e-6);
  const double z = clamped ? 1e-6 : c[2];
  const double r0 = (cam.fx * c[0] / z + cam.cx - u) * inv_sigma;
  const double r1 = (cam.fy * c[1] / z + cam.cy - v) * inv_sigma;
  Eigen::Matrix<double, 2, 3> dr_dc;
  dr_dc << cam.fx / z * inv_sigma, 0, clamped ? 0.0 : -cam.fx * c[0] / (z * z) * inv_sigma,  //
      0, cam.fy / z * inv_sigma, clamped ? 0.0 : -cam.fy * c[1] / (z * z) * inv_sigma;
  // Cauchy: r k(s), k = sqrt(g(x)), g(x) = log(1 + x) / x, x = s / c2, s = |r|^2.
  const double s = r0 * r0 + r1 * r1, x = s / cauchy_c2;
  double g, dg;
  if (x < 1e-6) {
    g = 1.0 - x * 0.5 + x * x / 3.0;
    dg = -0.5 + 2.0 * x / 3.0;
  } else {
    g = std::log(1.0 + x) / x;
    dg = (1.0 / (1.0 + x) - g) / x;
  }
  const double k = std::sqrt(g), dk_ds = dg / (2.0 * k) / cauchy_c2;
  const Eigen::Vector2d rv(r0, r1);
  const Eigen::Matrix2d dk = k * Eigen::Matrix2d::Identity() + (2.0 * dk_ds) * rv * rv.transpose();
  r[0] = k * r0;
  r[1] = k * r1;
  *dr_dp = dk * dr_dc * cam.R;
}

}  // namespace gaitlift::reconstruct::model
