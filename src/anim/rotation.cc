#include "gaitlift/anim/rotation.h"

#include <cmath>

#include "gaitlift/core/units.h"

namespace gaitlift::anim {

std::string EulerOrder::Name() const {
  std::string s;
  for (int a : axes) s += static_cast<char>('X' + a);
  return s;
}

bool EulerOrder::Parse(const std::string& name, EulerOrder* out) {
  if (name.size() != 3) return false;
  EulerOrder o;
  bool seen[3] = {false, false, false};
  for (int i = 0; i < 3; ++i) {
    const char c = static_cast<char>(std::toupper(static_cast<unsigned char>(name[i])));
    if (c < 'X' || c > 'Z' || seen[c - 'X']) return false;
    seen[c - 'X'] = true;
    o.axes[i] = c - 'X';
  }
  *out = o;
  return true;
}

Eigen::Matrix3d MatrixFromEulerDeg(const EulerOrder& order, const Eigen::Vector3d& angles_deg) {
  Eigen::Matrix3d R = Eigen::Matrix3d::Identity();
  for (int i = 0; i < 3; ++i) {
    R = R * Eigen::AngleAxisd(DegToRad(angles_deg[i]), Eigen::Vector3d::Unit(order.axes[i])).toRotationMatrix();
  }
  return R;
}

namespace {
// Wraps `a` by multiples of 360 to be nearest `ref`.
double Nearest(double a, double ref) { return a + 360.0 * std::round((ref - a) / 360.0); }
}  // namespace

Eigen::Vector3d EulerDegFromMatrix(const EulerOrder& order, const Eigen::Matrix3d& R,
                                   const Eigen::Vector3d& previous_deg) {
  // Solve R = R_i(a) R_j(b) R_k(c) for a Tait-Bryan order (i, j, k distinct).
  const int i = order.axes[0], j = order.axes[1], k = order.axes[2];
  // Parity: +1 for cyclic orders (XYZ, YZX, ZXY), -1 otherwise.
  const double s = ((j - i + 3) % 3 == 1) ? 1.0 : -1.0;
  const double sb = std::clamp(s * R(i, k), -1.0, 1.0);
  double b = std::asin(sb);
  double a = 0.0, c = 0.0;
  if (std::abs(sb) < 1.0 - 1e-12) {
    a = std::atan2(-s * R(j, k), R(k, k));
    c = std::atan2(-s * R(i, j), R(i, i));
  } else {
    // Gimbal lock: keep a at its previous value and put the rest in c.
    a = DegToRad(previous_deg[0]);
    const Eigen::Matrix3d Ra = Eigen::AngleAxisd(a, Eigen::Vector3d::Unit(i)).toRotationMatrix();
    const Eigen::Matrix3d rest = Ra.transpose() * R;  // = R_j(b) R_k(c)
    const Eigen::Matrix3d Rb = Eigen::AngleAxisd(b, Eigen::Vector3d::Unit(j)).toRotationMatrix();
    const Eigen::Matrix3d Rc = Rb.transpose() * rest;
    const int k1 = (k + 1) % 3, k2 = (k + 2) % 3;
    c = std::atan2(Rc(k2, k1), Rc(k1, k1));
  }
  Eigen::Vector3d first(RadToDeg(a), RadToDeg(b), RadToDeg(c));
  // The twin solution: (a + 180, 180 - b, c + 180).
  Eigen::Vector3d twin(RadToDeg(a) + 180.0, 180.0 - RadToDeg(b), RadToDeg(c) + 180.0);
  for (Eigen::Vector3d* v : {&first, &twin}) {
    for (int n = 0; n < 3; ++n) (*v)[n] = Nearest((*v)[n], previous_deg[n]);
  }
  return (first - previous_deg).squaredNorm() <= (twin - previous_deg).squaredNorm() ? first : twin;
}

double RotationAngleBetween(const Eigen::Quaterniond& a, const Eigen::Quaterniond& b) {
  const double s = a.coeffs().dot(b.coeffs()) < 0 ? -1.0 : 1.0;
  return 4.0 * std::atan2((a.coeffs() - s * b.coeffs()).norm(), (a.coeffs() + s * b.coeffs()).norm());
}

}  // namespace gaitlift::anim
