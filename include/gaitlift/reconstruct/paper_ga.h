// The paper's method, faithfully (Pan & Ma 2003; docs/paper/method.md):
// joints on their bearing rays a = (x, y, f)/|.| at depths K (eq. 1);
// rigidity (2) and coplanarity (3) measured by
//   N1 = sum over frame pairs (j, l) and links of | |A1(j)-A2(j)| - |A1(l)-A2(l)| |   (4)
//   N2 = sum of the joints' distances from a "virtual plane"                       (5)
//   N  = A N1 + B N2, A + B = 1                                                   (6)
// minimised over the depths K and the plane normal angles (theta_x, theta_y)
// by a genetic algorithm: binary encoding with 10 bits per parameter, K in
// [K_min, K_max], theta in [0, 180] deg, roulette selection of the fitter
// (fitness 1/(1+N)) into a mating pool, one-point crossover with probability
// 15 %, bit mutation 0.5 %, stop at a preset error. Seeded: runs repeat.
//
// Choices the paper leaves open, stated here: the depth genes are the first
// point's K in [K_min, K_max] and, for every other point, K relative to the
// plane through the first point, K = D / (a.n) (1 + d) with d in +-3 % (a
// free K per point in one wide interval leaves a GA with 15 % crossover
// lost in a 100-bit space even without noise); the normal from the angles is
// n = (cos theta_x, cos theta_y, sqrt(1 - cos^2 theta_x - cos^2 theta_y))
// (infeasible pairs get a large error); the virtual plane through the points
// for a given normal has D = mean(K a.n); N1 and N2 are divided by the mean
// link length so that N does not reward shrinking the figure (the paper's
// scale is fixed by its K interval); the best individual survives each
// generation (elitism); the 10-bit grid (0.18 deg in the angles) is refined
// by a Nelder-Mead descent on the same N (`polish`, on by default).
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <vector>

namespace gaitlift::reconstruct {

struct GaOptions {
  int bits = 10;
  int population = 60;
  int max_generations = 200;
  double crossover = 0.15;
  double mutation = 0.005;
  double weight_rigidity = 0.5;  // A; B = 1 - A.
  double stop_error = 1e-4;      // Preset error (normalised N) that stops the search.
  double k_min = 0.5, k_max = 10.0;  // Depth interval of the reference point.
  double depth_slack = 0.03;         // Other points: relative depth interval about the plane.
  bool polish = true;
  std::uint64_t seed = 1;
};

// One chain of points (k = 2 for a link, 3 for hip-knee-ankle) seen in F
// frames: rays[f][i] unit bearings in the camera frame; NaN = not seen.
struct GaProblem {
  std::vector<std::vector<Eigen::Vector3d>> rays;
  // When > 0, the first link's length: the error gains |mean length - known| so depths are metric.
  double known_first_link = 0.0;
};

struct GaResult {
  Eigen::Vector3d normal = Eigen::Vector3d::Zero();  // Unit, z >= 0.
  double plane_distance = 0.0;                       // D of n.x = D.
  std::vector<std::vector<double>> depths;           // K per frame and point (NaN where unseen).
  double error = 0.0;                                // N at the answer (normalised).
  int generations = 0;                               // Until the stop error (or the cap).
  std::vector<double> best_history;                  // Best N after each generation (GA only).
};

GaResult SolveGa(const GaProblem& problem, const GaOptions& options);
// N for given depths and normal (for reports and tests).
double PaperError(const GaProblem& problem, const std::vector<std::vector<double>>& depths,
                  const Eigen::Vector3d& normal, double weight_rigidity);

}  // namespace gaitlift::reconstruct

namespace gaitlift::reconstruct {

// The robust counterpart on the paper's own problem: a maximum-likelihood fit
// of one coplanar chain (Ceres): the plane (normal angles, distance) and, per
// frame, the first point in the plane and each link's angle in the plane,
// minimising the image-plane error of every observed point (f = 1 units),
// with the first link's length known. Started from a spread of plane normals;
// the best fit wins. In gaitlift_reconstruct_ceres (it runs Ceres Solver).
GaResult SolveChainMaximumLikelihood(const GaProblem& problem);

}  // namespace gaitlift::reconstruct
