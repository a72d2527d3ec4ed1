#include <ceres/ceres.h>

#include <cmath>

#include "gaitlift/reconstruct/paper_ga.h"

namespace gaitlift::reconstruct {
namespace {

// Plane parameters: (theta, phi, D): n = (sin t cos p, sin t sin p, cos t), n.x = D.
template <typename T>
void PlaneBasis(const T* plane, T n[3], T u[3], T v[3]) {
  using std::cos;
  using std::sin;
  n[0] = sin(plane[0]) * cos(plane[1]);
  n[1] = sin(plane[0]) * sin(plane[1]);
  n[2] = cos(plane[0]);
  // u: the plane's direction of x (projected), v = n x u.
  T ux = T(1) - n[0] * n[0], uy = -n[0] * n[1], uz = -n[0] * n[2];
  const T len = sqrt(ux * ux + uy * uy + uz * uz);
  u[0] = ux / len;
  u[1] = uy / len;
  u[2] = uz / len;
  v[0] = n[1] * u[2] - n[2] * u[1];
  v[1] = n[2] * u[0] - n[0] * u[2];
  v[2] = n[0] * u[1] - n[1] * u[0];
}

struct PointCost {
  double x, y;  // Observed image point (f = 1).
  int index;    // 0: the first point; k: after k links.
  double first_link;
  template <typename T>
  bool operator()(const T* plane, const T* frame, const T* rest_links, T* r) const {
    T n[3], u[3], v[3];
    PlaneBasis(plane, n, u, v);
    // The first point: plane[2] * n + frame[0] u + frame[1] v.
    T p[3];
    for (int i = 0; i < 3; ++i) p[i] = plane[2] * n[i] + frame[0] * u[i] + frame[1] * v[i];
    for (int k = 0; k < index; ++k) {
      const T len = k == 0 ? T(first_link) : rest_links[k - 1];
      using std::cos;
      using std::sin;
      for (int i = 0; i < 3; ++i) p[i] += len * (cos(frame[2 + k]) * u[i] + sin(frame[2 + k]) * v[i]);
    }
    r[0] = p[0] / p[2] - x;
    r[1] = p[1] / p[2] - y;
    return true;
  }
};

}  // namespace

GaResult SolveChainMaximumLikelihood(const GaProblem& problem) {
  const size_t F = problem.rays.size();
  const int k = F ? static_cast<int>(problem.rays[0].size()) : 0;
  GaResult best;
  double best_cost = INFINITY;
  const double first = problem.known_first_link > 0 ? problem.known_first_link : 1.0;
  for (int ti = 0; ti < 4; ++ti) {
    for (int pi = 0; pi < 8; ++pi) {
      double plane[3] = {0.15 + 0.35 * ti, 2 * M_PI * pi / 8.0, 3.0};
      std::vector<std::array<double, 4>> frames(F);
      std::vector<double> rest(std::max(1, k - 2), first);
      ceres::Problem p;
      // Start: every first point where its ray meets the start plane, links along u.
      double n[3], u[3], v[3];
      PlaneBasis(plane, n, u, v);
      for (size_t f = 0; f < F; ++f) {
        const Eigen::Vector3d& a = problem.rays[f][0];
        const Eigen::Vector3d N(n[0], n[1], n[2]), U(u[0], u[1], u[2]), V(v[0], v[1], v[2]);
        Eigen::Vector3d q = a * (plane[2] / std::max(1e-3, a.dot(N)));
        frames[f] = {q.dot(U), q.dot(V), 0.0, 0.0};
        if (k > 1 && !std::isnan(problem.rays[f][1].x())) {
          const Eigen::Vector3d& b = problem.rays[f][1];
          const Eigen::Vector3d qb = b * (plane[2] / std::max(1e-3, b.dot(N)));
          frames[f][2] = std::atan2((qb - q).dot(V), (qb - q).dot(U));
        }
        for (int i = 0; i < k; ++i) {
          const Eigen::Vector3d& a_i = problem.rays[f][i];
          if (std::isnan(a_i.x())) continue;
          p.AddResidualBlock(new ceres::AutoDiffCostFunction<PointCost, 2, 3, 4, 1>(
                                 new PointCost{a_i.x() / a_i.z(), a_i.y() / a_i.z(), i, first}),
                             nullptr, plane, frames[f].data(), rest.data());
        }
      }
      if (k < 3) p.SetParameterBlockConstant(rest.data());
      ceres::Solver::Options o;
      o.linear_solver_type = ceres::DENSE_QR;
      o.max_num_iterations = 200;
      o.function_tolerance = 1e-16;
      o.gradient_tolerance = 1e-16;
      o.parameter_tolerance = 1e-14;
      o.logging_type = ceres::SILENT;
      ceres::Solver::Summary s;
      ceres::Solve(o, &p, &s);
      if (!s.IsSolutionUsable() || s.final_cost >= best_cost) continue;
      PlaneBasis(plane, n, u, v);
      Eigen::Vector3d N(n[0], n[1], n[2]);
      double D = plane[2];
      if (N.z() < 0) {
        N = -N;
        D = -D;
      }
      if (D <= 0) continue;  // Behind the camera.
      best_cost = s.final_cost;
      best.normal = N;
      best.plane_distance = D;
      best.generations = static_cast<int>(s.iterations.size());
      best.depths.assign(F, std::vector<double>(k, std::nan("")));
      for (size_t f = 0; f < F; ++f) {
        for (int i = 0; i < k; ++i) {
          const Eigen::Vector3d& a = problem.rays[f][i];
          if (!std::isnan(a.x())) best.depths[f][i] = D / a.dot(N);
        }
      }
      best.error = s.final_cost;
    }
  }
  return best;
}

}  // namespace gaitlift::reconstruct
