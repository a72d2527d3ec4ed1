// The paper's simulated experiment (section 5), for both solvers: one link of
// length sqrt(3) on the plane x + y + 2z = 6, focal length 1, 4 frames;
// uniform noise of p % of the image coordinate on one endpoint (the first
// link's first endpoint in every frame) or on both, p = 0..12; 20 trials per
// level. Prints CSV: solver, mode, noise_pct, trial, nx, ny (of n = (nx, ny, 1)),
// error N, endpoint x y z (frame 0, first endpoint), generations until the
// GA's best error is within 5 % of its final value (cap 400, or the preset
// stop error: the error the true depths have on the noisy rays).
#include <Eigen/Geometry>
#include <cstdio>
#include <random>

#include "gaitlift/core/units.h"
#include "gaitlift/reconstruct/paper_ga.h"

using gaitlift::reconstruct::GaOptions;
using gaitlift::reconstruct::GaProblem;
using gaitlift::reconstruct::GaResult;

namespace {

std::vector<std::pair<Eigen::Vector3d, Eigen::Vector3d>> Links() {
  const Eigen::Vector3d n(1, 1, 2);
  auto on_plane = [&](double x, double y) {
    const Eigen::Vector3d a(x, y, 1);
    return Eigen::Vector3d(a * (6.0 / a.dot(n)));
  };
  auto exact = [&](const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
    Eigen::Vector3d d = b - a;
    d -= d.dot(n.normalized()) * n.normalized();
    return std::pair<Eigen::Vector3d, Eigen::Vector3d>{a, a + std::sqrt(3.0) * d.normalized()};
  };
  std::vector<std::pair<Eigen::Vector3d, Eigen::Vector3d>> l = {exact(on_plane(2.0, 2.0), on_plane(0.403, 0.62)),
                                                                exact(on_plane(5.0, 5.0), on_plane(1.39, 0.788))};
  const Eigen::Vector3d p = l[0].first + Eigen::Vector3d(0.3, -0.2, 0);
  const Eigen::Vector3d p_on = p - ((p.dot(n) - 6.0) / n.squaredNorm()) * n;
  for (double deg : {25.0, -40.0}) {
    const Eigen::Vector3d d = Eigen::AngleAxisd(gaitlift::DegToRad(deg), n.normalized()) * (l[0].second - l[0].first);
    l.push_back({p_on, p_on + d.normalized() * std::sqrt(3.0)});
  }
  return l;
}

}  // namespace

int main() {
  const auto links = Links();
  std::printf("solver,mode,noise_pct,trial,nx,ny,error,end_x,end_y,end_z,generations\n");
  for (int both = 0; both < 2; ++both) {
    for (int pct = 0; pct <= 12; ++pct) {
      for (int trial = 0; trial < (pct == 0 ? 1 : 20); ++trial) {
        std::mt19937_64 rng(1000 * pct + 7 * trial + both);
        std::uniform_real_distribution<double> u(-1.0, 1.0);
        GaProblem p;
        for (const auto& [a, b] : links) {
          Eigen::Vector2d ia = a.head<2>() / a.z(), ib = b.head<2>() / b.z();
          ia = ia.cwiseProduct(Eigen::Vector2d(1 + pct / 100.0 * u(rng), 1 + pct / 100.0 * u(rng)));
          if (both) ib = ib.cwiseProduct(Eigen::Vector2d(1 + pct / 100.0 * u(rng), 1 + pct / 100.0 * u(rng)));
          p.rays.push_back({Eigen::Vector3d(ia.x(), ia.y(), 1).normalized(), Eigen::Vector3d(ib.x(), ib.y(), 1).normalized()});
        }
        p.known_first_link = std::sqrt(3.0);
        // The preset error: 1.2 times what the true depths score on these noisy rays.
        std::vector<std::vector<double>> K_true;
        for (size_t f = 0; f < links.size(); ++f) {
          K_true.push_back({links[f].first.dot(p.rays[f][0]), links[f].second.dot(p.rays[f][1])});
        }
        const double n_true = gaitlift::reconstruct::PaperError(p, K_true, Eigen::Vector3d(1, 1, 2).normalized(), 0.5);
        GaOptions o;
        o.seed = 11 + trial;
        o.k_min = 0.5;
        o.k_max = 8.0;
        o.max_generations = 400;
        o.stop_error = std::max(1e-4, n_true);
        for (int solver = 0; solver < 2; ++solver) {
          const GaResult r = solver == 0 ? gaitlift::reconstruct::SolveGa(p, o)
                                         : gaitlift::reconstruct::SolveChainMaximumLikelihood(p);
          const Eigen::Vector3d end = r.depths[0][0] * p.rays[0][0];
          const double N = gaitlift::reconstruct::PaperError(p, r.depths, r.normal, 0.5);
          // Converged: the first generation whose best error is within 5 % of the last.
          int converged = 0;
          if (!r.best_history.empty()) {
            const double last = r.best_history.back();
            while (converged < static_cast<int>(r.best_history.size()) && r.best_history[converged] > 1.05 * last) ++converged;
            ++converged;
          }
          std::printf("%s,%s,%d,%d,%.6f,%.6f,%.6g,%.6f,%.6f,%.6f,%d\n", solver == 0 ? "ga" : "robust",
                      both ? "both" : "one", pct, trial, r.normal.x() / r.normal.z(), r.normal.y() / r.normal.z(), N,
                      end.x(), end.y(), end.z(), solver == 0 ? converged : 0);
        }
      }
    }
  }
  return 0;
}
