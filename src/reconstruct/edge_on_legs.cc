#include "edge_on_legs.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace gaitlift::reconstruct {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr int kMaxCandidates = 4;
// A ray that misses its sphere (noise, or the start's range a little off)
// gives the one point nearest it, at this cost per metre of the miss.
constexpr double kMissSigmaM = 0.03;
// Knees bend backwards, up to ~140 degrees (held to walking's 60-70 the
// head-on walks fared worse); thighs swing within ~-45..+70 degrees. Beyond,
// angles cost as a tenth of a radian for 1 sigma.
constexpr double kOutsideSigmaRad = 0.1;
constexpr double kMinFlexionRad = 0.0, kMaxFlexionRad = 2.4;
constexpr double kMinThighRad = -0.8, kMaxThighRad = 1.2;

// Points at distance `radius` from `centre` along the ray c + t d (t > 0):
// one or two, or the ray's nearest point in front of c with the miss in
// metres; none if the sphere is behind c.
int SphereHits(const Eigen::Vector3d& c, const Eigen::Vector3d& d, const Eigen::Vector3d& centre, double radius,
               Eigen::Vector3d out[2], double* miss_m) {
  const Eigen::Vector3d oc = c - centre;
  const double b = d.dot(oc);
  const double disc = b * b - (oc.squaredNorm() - radius * radius);
  *miss_m = 0.0;
  if (disc < 0) {
    if (b >= 0) return 0;  // The nearest point is behind the camera.
    out[0] = c - b * d;
    *miss_m = (out[0] - centre).norm() - radius;
    return 1;
  }
  const double root = std::sqrt(disc);
  int n = 0;
  for (double t : {-b - root, -b + root}) {
    if (t > 0) out[n++] = c + t * d;
  }
  return n;
}

double Outside(double v, double lo, double hi) {
  const double e = v < lo ? lo - v : v > hi ? v - hi : 0.0;
  return (e / kOutsideSigmaRad) * (e / kOutsideSigmaRad);
}

struct Candidate {
  std::array<double, 2> angles;
  double cost;
};

int Candidates(const EdgeOnLegFrame& fr, const Eigen::Vector3d& c, const EdgeOnLegOptions& o,
               Candidate out[kMaxCandidates]) {
  auto angle = [&](const Eigen::Vector3d& v) { return std::atan2(v.dot(fr.fwd), v.dot(fr.down)); };
  Eigen::Vector3d knees[2], ankles[2];
  double knee_miss = 0, ankle_miss = 0;
  const int nk = SphereHits(c, fr.knee_ray, fr.hip_m, o.thigh_m, knees, &knee_miss);
  int n = 0;
  for (int i = 0; i < nk; ++i) {
    const double alpha = angle(knees[i] - fr.hip_m);
    const Eigen::Vector3d knee = fr.hip_m + o.thigh_m * (std::cos(alpha) * fr.down + std::sin(alpha) * fr.fwd);
    const int na = SphereHits(c, fr.ankle_ray, knee, o.shank_m, ankles, &ankle_miss);
    for (int j = 0; j < na; ++j) {
      const double beta = std::remainder(alpha - angle(ankles[j] - knee), 2 * M_PI);
      const double miss = (knee_miss * knee_miss + ankle_miss * ankle_miss) / (kMissSigmaM * kMissSigmaM);
      out[n++] = {{alpha, beta},
                  miss + Outside(alpha, kMinThighRad, kMaxThighRad) + Outside(beta, kMinFlexionRad, kMaxFlexionRad)};
    }
  }
  return n;
}

double Step(const std::array<double, 2>& a, const std::array<double, 2>& b, double inv_sigma) {
  const double d0 = (b[0] - a[0]) * inv_sigma, d1 = (b[1] - a[1]) * inv_sigma;
  return d0 * d0 + d1 * d1;
}

double Bend(const std::array<double, 2>& a, const std::array<double, 2>& b, const std::array<double, 2>& c,
            double inv_sigma) {
  const double d0 = (c[0] - 2 * b[0] + a[0]) * inv_sigma, d1 = (c[1] - 2 * b[1] + a[1]) * inv_sigma;
  return d0 * d0 + d1 * d1;
}

}  // namespace

std::vector<std::array<double, 2>> ChooseEdgeOnLegAngles(const std::vector<EdgeOnLegFrame>& run,
                                                         const Eigen::Vector3d& camera_centre_m,
                                                         const EdgeOnLegOptions& options,
                                                         const std::optional<std::array<double, 2>>& before,
                                                         const std::optional<std::array<double, 2>>& after) {
  const int n = static_cast<int>(run.size());
  std::vector<std::array<double, 2>> result(n, {0.0, 0.0});
  if (n == 0) return result;
  // The steps and bends of the chosen angles carry the candidates' noise
  // too: a difference of two, 2 sigma^2; of three (1, -2, 1), 6 sigma^2.
  const double dt = options.frame_dt_s, c2 = options.candidate_sigma_rad * options.candidate_sigma_rad;
  const double inv_rate = 1.0 / std::sqrt(std::pow(options.rate_rad_s * dt, 2) + 2 * c2);
  const double inv_accel = 1.0 / std::sqrt(std::pow(options.accel_rad_s2 * dt * dt, 2) + 6 * c2);

  std::vector<std::array<Candidate, kMaxCandidates>> cand(n);
  std::vector<int> count(n);
  for (int f = 0; f < n; ++f) {
    count[f] = Candidates(run[f], camera_centre_m, options, cand[f].data());
    if (count[f] == 0) {  // Both rays behind the camera: no pose; a bent knee under the hip.
      cand[f][0] = {{0.0, 0.3}, 0.0};
      count[f] = 1;
    }
  }

  // cost[f][j][k]: the best chain ending with candidate j at f-1 and k at f;
  // from[f][j][k] the candidate at f-2 it came through.
  using Table = std::array<std::array<double, kMaxCandidates>, kMaxCandidates>;
  using Back = std::array<std::array<int, kMaxCandidates>, kMaxCandidates>;
  std::vector<Table> cost(n);
  std::vector<Back> from(n);
  for (auto& t : cost) {
    for (auto& row : t) row.fill(kInf);
  }
  for (int k = 0; k < count[0]; ++k) {
    cost[0][0][k] = cand[0][k].cost + (before ? Step(*before, cand[0][k].angles, inv_rate) : 0.0);
  }
  for (int f = 1; f < n; ++f) {
    const int nj = f == 1 ? 1 : count[f - 2];
    for (int k = 0; k < count[f - 1]; ++k) {
      for (int m = 0; m < count[f]; ++m) {
        const auto& pk = cand[f - 1][k].angles;
        const auto& pm = cand[f][m].angles;
        double best = kInf;
        int arg = 0;
        for (int j = 0; j < nj; ++j) {
          double c = cost[f - 1][j][k];
          if (!(c < kInf)) continue;
          if (f >= 2) {
            c += Bend(cand[f - 2][j].angles, pk, pm, inv_accel);
          } else if (before) {
            c += Bend(*before, pk, pm, inv_accel);
          }
          if (c < best) {
            best = c;
            arg = j;
          }
        }
        cost[f][k][m] = best + Step(pk, pm, inv_rate) + cand[f][m].cost;
        from[f][k][m] = arg;
      }
    }
  }
  // The best final pair, then back through the table.
  double best = kInf;
  int bj = 0, bk = 0;
  const int nj = n == 1 ? 1 : count[n - 2];
  for (int j = 0; j < nj; ++j) {
    for (int k = 0; k < count[n - 1]; ++k) {
      const double c = cost[n - 1][j][k] + (after ? Step(cand[n - 1][k].angles, *after, inv_rate) : 0.0);
      if (c < best) {
        best = c;
        bj = j;
        bk = k;
      }
    }
  }
  int k = bk, j = bj;
  for (int f = n - 1; f >= 0; --f) {
    result[f] = cand[f][k].angles;
    if (f == 0) break;
    const int i = from[f][j][k];
    k = j;
    j = i;
  }
  return result;
}

}  // namespace gaitlift::reconstruct
