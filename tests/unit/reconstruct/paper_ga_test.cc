// The paper's simulated experiment (section 5): one rigid link of length
// sqrt(3) on the plane x + y + 2z = 6, focal length 1, 4 frames; two of the
// frames are printed in the paper, the other two are made here on the same
// plane with the same length.
#include "gaitlift/reconstruct/paper_ga.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>

#include "gaitlift/core/units.h"

namespace gaitlift::reconstruct {
namespace {

std::vector<std::pair<Eigen::Vector3d, Eigen::Vector3d>> PaperLinks() {
  const Eigen::Vector3d n(1, 1, 2);
  auto on_plane = [&](double x, double y) {  // The point of image (x, y) on the plane (f = 1).
    const Eigen::Vector3d a(x, y, 1);
    return Eigen::Vector3d(a * (6.0 / a.dot(n)));
  };
  // The printed image points carry 3 decimals; the exact link keeps their
  // direction within the plane and the length sqrt(3).
  auto exact = [&](const Eigen::Vector3d& a, const Eigen::Vector3d& b_approx) {
    Eigen::Vector3d d = b_approx - a;
    d -= d.dot(n.normalized()) * n.normalized();
    return std::pair<Eigen::Vector3d, Eigen::Vector3d>{a, a + std::sqrt(3.0) * d.normalized()};
  };
  std::vector<std::pair<Eigen::Vector3d, Eigen::Vector3d>> links;
  links.push_back(exact(on_plane(2.0, 2.0), on_plane(0.403, 0.62)));
  links.push_back(exact(on_plane(5.0, 5.0), on_plane(1.39, 0.788)));
  // Two more: the first link turned within the plane about its first endpoint.
  const Eigen::Vector3d axis = n.normalized();
  for (double deg : {25.0, -40.0}) {
    const Eigen::Vector3d p = links[0].first + Eigen::Vector3d(0.3, -0.2, -0.05).cwiseProduct(Eigen::Vector3d(1, 1, 0)) ;
    const Eigen::Vector3d p_on = p - ((p.dot(n) - 6.0) / n.squaredNorm()) * n;
    const Eigen::Vector3d d = Eigen::AngleAxisd(DegToRad(deg), axis) * (links[0].second - links[0].first);
    links.push_back({p_on, p_on + d.normalized() * std::sqrt(3.0)});
  }
  return links;
}

GaProblem ProblemFrom(const std::vector<std::pair<Eigen::Vector3d, Eigen::Vector3d>>& links) {
  GaProblem p;
  for (const auto& [a, b] : links) p.rays.push_back({a.normalized(), b.normalized()});
  p.known_first_link = std::sqrt(3.0);
  return p;
}

TEST(PaperGa, TheSimulatedLinkIsOnThePlaneWeExpect) {
  const auto links = PaperLinks();
  EXPECT_NEAR(links[0].first.x(), 2.0, 1e-12);
  EXPECT_NEAR(links[0].first.z(), 1.0, 1e-12);
  for (const auto& [a, b] : links) {
    EXPECT_NEAR((a - b).norm(), std::sqrt(3.0), 1e-12);
    EXPECT_NEAR(a.dot(Eigen::Vector3d(1, 1, 2)), 6.0, 1e-9);
  }
}

TEST(PaperGa, NoiseFreeRecoversNormalAndEndpointWithin1e3) {
  const auto links = PaperLinks();
  GaProblem p = ProblemFrom(links);
  // Exact lengths: rebuild the printed frames' second endpoints at sqrt(3) along their image rays' plane points.
  GaOptions o;
  o.seed = 3;
  o.k_min = 0.5;
  o.k_max = 8.0;
  const GaResult r = SolveGa(p, o);
  const Eigen::Vector3d expected = Eigen::Vector3d(0.5, 0.5, 1.0).normalized();
  EXPECT_LT((r.normal - expected).norm(), 1e-3) << r.normal.transpose();
  const Eigen::Vector3d end = r.depths[0][0] * p.rays[0][0];
  EXPECT_LT((end - Eigen::Vector3d(2, 2, 1)).norm(), 1e-3) << end.transpose();
  EXPECT_GT(r.generations, 0);
}

TEST(ChainMaximumLikelihood, NoiseFreeRecoversNormalAndEndpointWithin1e3) {
  const GaProblem p = ProblemFrom(PaperLinks());
  const GaResult r = SolveChainMaximumLikelihood(p);
  const Eigen::Vector3d expected = Eigen::Vector3d(0.5, 0.5, 1.0).normalized();
  EXPECT_LT((r.normal - expected).norm(), 1e-3) << r.normal.transpose();
  const Eigen::Vector3d end = r.depths[0][0] * p.rays[0][0];
  EXPECT_LT((end - Eigen::Vector3d(2, 2, 1)).norm(), 1e-3) << end.transpose();
  EXPECT_NEAR(r.plane_distance, 6.0 / std::sqrt(6.0), 1e-3);  // x + y + 2z = 6 with a unit normal.
}

TEST(PaperGa, SameSeedSameAnswer) {
  const GaProblem p = ProblemFrom(PaperLinks());
  GaOptions o;
  o.polish = false;
  o.max_generations = 30;
  const GaResult a = SolveGa(p, o), b = SolveGa(p, o);
  EXPECT_EQ(a.normal, b.normal);
  EXPECT_EQ(a.generations, b.generations);
}

}  // namespace
}  // namespace gaitlift::reconstruct
