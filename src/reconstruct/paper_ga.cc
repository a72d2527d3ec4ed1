

#include "gaitlift/reconstruct/paper_ga.h"

#include <algorithm>
#include <cmath>
#include <random>

#include "gaitlift/core/units.h"

namespace gaitlift::reconstruct {
namespace {

bool Seen(const Eigen::Vector3d& a) { return !std::isnan(a.x()); }

// Normal from the two angles; false when no unit normal has those angles.
bool NormalFromAngles(double tx_deg, double ty_deg, Eigen::Vector3d* n) {
  const double cx = std::cos(DegToRad(tx_deg)), cy = std::cos(DegToRad(ty_deg));
  const double z2 = 1.0 - cx * cx - cy * cy;
  if (z2 < 0) return false;
  *n = Eigen::Vector3d(cx, cy, std::sqrt(z2));
  return true;
}

void AnglesFromNormal(const Eigen::Vector3d& n, double* tx, double* ty) {
  *tx = RadToDeg(std::acos(std::clamp(n.x(), -1.0, 1.0)));
  *ty = RadToDeg(std::acos(std::clamp(n.y(), -1.0, 1.0)));
}

struct Terms {
  double n1 = 0, n2 = 0, known = 0, mean_link = 0;
};

Terms ErrorTerms(const GaProblem& p, const std::vector<std::vector<double>>& K, const Eigen::Vector3d& n) {
  Terms t;
  const size_t F = p.rays.size();
  const size_t k = F ? p.rays[0].size() : 0;
  std::vector<std::vector<double>> len(k > 0 ? k - 1 : 0, std::vector<double>(F, std::nan("")));
  double sum_len = 0;
  int num_len = 0;
  double sum_d = 0;
  int num_d = 0;
  for (size_t f = 0; f < F; ++f) {
    for (size_t i = 0; i + 1 < k; ++i) {
      if (!Seen(p.rays[f][i]) || !Seen(p.rays[f][i + 1])) continue;
      len[i][f] = (K[f][i] * p.rays[f][i] - K[f][i + 1] * p.rays[f][i + 1]).norm();
      sum_len += len[i][f];
      ++num_len;
    }
    for (size_t i = 0; i < k; ++i) {
      if (!Seen(p.rays[f][i])) continue;
      sum_d += K[f][i] * p.rays[f][i].dot(n);
      ++num_d;
    }
  }
  if (num_len == 0 || num_d == 0) return t;
  t.mean_link = sum_len / num_len;
  const double D = sum_d / num_d;
  int pairs = 0;
  for (const auto& l : len) {
    for (size_t a = 0; a < F; ++a) {
      if (std::isnan(l[a])) continue;
      for (size_t b = a + 1; b < F; ++b) {
        if (std::isnan(l[b])) continue;
        t.n1 += std::abs(l[a] - l[b]);
        ++pairs;
      }
    }
  }
  for (size_t f = 0; f < F; ++f) {
    for (size_t i = 0; i < k; ++i) {
      if (Seen(p.rays[f][i])) t.n2 += std::abs(K[f][i] * p.rays[f][i].dot(n) - D);
    }
  }
  t.n1 /= std::max(1, pairs) * t.mean_link;
  t.n2 /= num_d * t.mean_link;
  if (p.known_first_link > 0) {
    double s = 0;
    int c = 0;
    for (double v : len[0]) {
      if (!std::isnan(v)) {
        s += v;
        ++c;
      }
    }
    if (c) t.known = std::abs(s / c - p.known_first_link) / p.known_first_link;
  }
  return t;
}

// A chromosome: the 2 normal angles, the depth K of the first seen point
// (in [K_min, K_max]), then for every other seen point its depth as a
// relative offset from the plane through that point: K = D / (a.n) (1 + d),
// d in [-depth_slack, +depth_slack].
struct Layout {
  std::vector<std::pair<size_t, size_t>> points;  // (frame, index) of each seen point; [0] is the reference.
  int genes() const { return 2 + static_cast<int>(points.size()); }
};

class Ga {
 public:
  Ga(const GaProblem& p, const GaOptions& o) : p_(p), o_(o), rng_(o.seed) {
    for (size_t f = 0; f < p.rays.size(); ++f) {
      for (size_t i = 0; i < p.rays[f].size(); ++i) {
        if (Seen(p.rays[f][i])) layout_.points.push_back({f, i});
      }
    }
    max_int_ = (1u << o.bits) - 1;
  }

  double Decode(const std::vector<uint8_t>& bits, int gene, double lo, double hi) const {
    unsigned v = 0;
    for (int b = 0; b < o_.bits; ++b) v = (v << 1) | bits[gene * o_.bits + b];
    return lo + (hi - lo) * v / max_int_;
  }

  double Error(const std::vector<uint8_t>& bits, Eigen::Vector3d* n_out, std::vector<std::vector<double>>* K_out) const {
    Eigen::Vector3d n;
    const double tx = Decode(bits, 0, 0.0, 180.0), ty = Decode(bits, 1, 0.0, 180.0);
    std::vector<std::vector<double>> K(p_.rays.size(), std::vector<double>(p_.rays.empty() ? 0 : p_.rays[0].size(), std::nan("")));
    for (size_t g = 0; g < layout_.points.size(); ++g) {
      K[layout_.points[g].first][layout_.points[g].second] = Decode(bits, 2 + static_cast<int>(g), o_.k_min, o_.k_max);
    }
    if (!NormalFromAngles(tx, ty, &n)) return 1e3 + std::abs(std::cos(DegToRad(tx))) + std::abs(std::cos(DegToRad(ty)));
    const Terms t = ErrorTerms(p_, K, n);
    if (n_out) *n_out = n;
    if (K_out) *K_out = K;
    return o_.weight_rigidity * t.n1 + (1 - o_.weight_rigidity) * t.n2 + t.known;
  }

  GaResult Run() {
    const int L = layout_.genes() * o_.bits;
    const int P = std::max(4, o_.population);
    std::bernoulli_distribution coin(0.5);
    std::uniform_real_distribution<double> u(0.0, 1.0);
    std::vector<std::vector<uint8_t>> pop(P, std::vector<uint8_t>(L));
    for (auto& c : pop) {
      for (auto& b : c) b = coin(rng_) ? 1 : 0;
    }
    // The offsets start on the plane (d = 0 is the middle of the gene's range).
    for (auto& c : pop) {
      for (int g = 3; g < layout_.genes(); ++g) {
        for (int b = 0; b < o_.bits; ++b) c[g * o_.bits + b] = b == 0 ? 1 : 0;
      }
    }
    std::vector<double> err(P);
    for (int i = 0; i < P; ++i) err[i] = Error(pop[i], nullptr, nullptr);
    int gen = 0;
    auto best_index = [&] { return static_cast<int>(std::min_element(err.begin(), err.end()) - err.begin()); };
    while (gen < o_.max_generations && err[best_index()] > o_.stop_error) {
      ++gen;
      // Roulette selection into the mating pool, fitness 1 / (1 + N).
      std::vector<double> fit(P);
      double total = 0;
      for (int i = 0; i < P; ++i) total += fit[i] = 1.0 / (1.0 + err[i]);
      std::vector<std::vector<uint8_t>> pool(P);
      for (int i = 0; i < P; ++i) {
        double r = u(rng_) * total;
        int k = 0;
        while (k + 1 < P && (r -= fit[k]) > 0) ++k;
        pool[i] = pop[k];
      }
      for (int i = 0; i + 1 < P; i += 2) {
        if (u(rng_) < o_.crossover) {
          const int cut = 1 + static_cast<int>(u(rng_) * (L - 1));
          for (int b = cut; b < L; ++b) std::swap(pool[i][b], pool[i + 1][b]);
        }
      }
      for (auto& c : pool) {
        for (auto& b : c) {
          if (u(rng_) < o_.mutation) b ^= 1;
        }
      }
      const int best = best_index();
      pool[0] = pop[best];  // Elitism.
      const double best_err = err[best];
      pop.swap(pool);
      err[0] = best_err;
      for (int i = 1; i < P; ++i) err[i] = Error(pop[i], nullptr, nullptr);
      history_.push_back(err[best_index()]);
    }
    GaResult r;
    r.generations = gen;
    r.best_history = history_;
    r.error = Error(pop[best_index()], &r.normal, &r.depths);
    return r;
  }

 private:
  const GaProblem& p_;
  const GaOptions& o_;
  std::mt19937_64 rng_;
  Layout layout_;
  unsigned max_int_ = 1023;
  std::vector<double> history_;
};

// Depths on the plane n.x = D: K = D / (a.n).
std::vector<std::vector<double>> PlaneDepths(const GaProblem& p, const Eigen::Vector3d& n, double D) {
  std::vector<std::vector<double>> K(p.rays.size());
  for (size_t f = 0; f < p.rays.size(); ++f) {
    for (const Eigen::Vector3d& a : p.rays[f]) {
      const double d = a.dot(n);
      K[f].push_back(Seen(a) && std::abs(d) > 1e-9 ? D / d : std::nan(""));
    }
  }
  return K;
}

// Nelder-Mead over the normal angles with depths on the plane (D fixed; the
// rigidity error is scale-free), then D from the known length if any.
void Polish(const GaProblem& p, const GaOptions& o, GaResult* r) {
  double tx, ty;
  AnglesFromNormal(r->normal, &tx, &ty);
  double D = 0;
  int c = 0;
  for (size_t f = 0; f < p.rays.size(); ++f) {
    for (size_t i = 0; i < p.rays[f].size(); ++i) {
      if (Seen(p.rays[f][i])) {
        D += r->depths[f][i] * p.rays[f][i].dot(r->normal);
        ++c;
      }
    }
  }
  D = c ? D / c : 1.0;
  auto f = [&](const Eigen::Vector2d& x) {
    Eigen::Vector3d n;
    if (!NormalFromAngles(x[0], x[1], &n)) return 1e3;
    GaProblem q = p;
    q.known_first_link = 0;
    const Terms t = ErrorTerms(q, PlaneDepths(p, n, D), n);
    return o.weight_rigidity * t.n1 + (1 - o.weight_rigidity) * t.n2;
  };
  std::vector<Eigen::Vector2d> s = {{tx, ty}, {tx + 0.5, ty}, {tx, ty + 0.5}};
  std::vector<double> v = {f(s[0]), f(s[1]), f(s[2])};
  for (int it = 0; it < 400; ++it) {
    std::vector<int> idx = {0, 1, 2};
    std::sort(idx.begin(), idx.end(), [&](int a, int b) { return v[a] < v[b]; });
    const Eigen::Vector2d best = s[idx[0]], mid = s[idx[1]], worst = s[idx[2]];
    if ((worst - best).norm() < 1e-9) break;
    const Eigen::Vector2d cen = 0.5 * (best + mid);
    const Eigen::Vector2d refl = cen + (cen - worst);
    const double fr = f(refl);
    if (fr < v[idx[0]]) {
      const Eigen::Vector2d exp = cen + 2.0 * (cen - worst);
      const double fe = f(exp);
      s[idx[2]] = fe < fr ? exp : refl;
      v[idx[2]] = std::min(fe, fr);
    } else if (fr < v[idx[1]]) {
      s[idx[2]] = refl;
      v[idx[2]] = fr;
    } else {
      const Eigen::Vector2d con = cen + 0.5 * (worst - cen);
      const double fc = f(con);
      if (fc < v[idx[2]]) {
        s[idx[2]] = con;
        v[idx[2]] = fc;
      } else {
        for (int k : {idx[1], idx[2]}) {
          s[k] = best + 0.5 * (s[k] - best);
          v[k] = f(s[k]);
        }
      }
    }
  }
  const int b = static_cast<int>(std::min_element(v.begin(), v.end()) - v.begin());
  Eigen::Vector3d n;
  if (!NormalFromAngles(s[b][0], s[b][1], &n)) return;
  std::vector<std::vector<double>> K = PlaneDepths(p, n, D);
  if (p.known_first_link > 0) {
    double sum = 0;
    int cnt = 0;
    for (size_t fr = 0; fr < p.rays.size(); ++fr) {
      if (Seen(p.rays[fr][0]) && Seen(p.rays[fr][1])) {
        sum += (K[fr][0] * p.rays[fr][0] - K[fr][1] * p.rays[fr][1]).norm();
        ++cnt;
      }
    }
    if (cnt && sum > 0) {
      D *= p.known_first_link / (sum / cnt);
      K = PlaneDepths(p, n, D);
    }
  }
  r->normal = n;
  r->plane_distance = D;
  r->depths = K;
  r->error = PaperError(p, K, n, o.weight_rigidity);
}

}  // namespace

double PaperError(const GaProblem& p, const std::vector<std::vector<double>>& K, const Eigen::Vector3d& n,
                  double weight_rigidity) {
  const Terms t = ErrorTerms(p, K, n);
  return weight_rigidity * t.n1 + (1 - weight_rigidity) * t.n2 + t.known;
}

GaResult SolveGa(const GaProblem& problem, const GaOptions& options) {
  Ga ga(problem, options);
  GaResult r = ga.Run();
  if (r.normal.norm() > 0) {
    double D = 0;
    int c = 0;
    for (size_t f = 0; f < problem.rays.size(); ++f) {
      for (size_t i = 0; i < problem.rays[f].size(); ++i) {
        if (Seen(problem.rays[f][i])) {
          D += r.depths[f][i] * problem.rays[f][i].dot(r.normal);
          ++c;
        }
      }
    }
    r.plane_distance = c ? D / c : 0;
  }
  if (options.polish && r.normal.norm() > 0) Polish(problem, options, &r);
  return r;
}

}  // namespace gaitlift::reconstruct
