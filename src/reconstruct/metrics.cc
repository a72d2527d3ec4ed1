#include "gaitlift/reconstruct/metrics.h"

#include <Eigen/Dense>
#include <map>
#include <nlohmann/json.hpp>

#include "gaitlift/core/text.h"

namespace gaitlift::reconstruct {
namespace {

Eigen::Vector3d Root(const JointTrajectories3d& t, size_t f) {
  const Eigen::Vector3d& l = t.at(f, Joint::kLHip);
  const Eigen::Vector3d& r = t.at(f, Joint::kRHip);
  if (!l.array().isNaN().any() && !r.array().isNaN().any()) return 0.5 * (l + r);
  return t.at(f, Joint::kMidHip);
}

// Similarity transform (s, R, t) that best maps `from` onto `to` (Umeyama).
Eigen::Matrix3Xd Align(const Eigen::Matrix3Xd& from, const Eigen::Matrix3Xd& to) {
  if (from.cols() < 3) return from.colwise() + (to.rowwise().mean() - from.rowwise().mean());
  const Eigen::Matrix4d T = Eigen::umeyama(from, to, true);
  return (T.topLeftCorner<3, 3>() * from).colwise() + T.topRightCorner<3, 1>();
}

struct Accum {
  double sum = 0, sum_rr = 0, sum_pa = 0, sum_wa = 0;
  size_t n = 0, n_rr = 0;
  JointErrors Finish() const {
    JointErrors e;
    e.count = n;
    if (n) {
      e.mpjpe_mm = 1000.0 * sum / static_cast<double>(n);
      e.pa_mpjpe_mm = 1000.0 * sum_pa / static_cast<double>(n);
      e.wa_mpjpe_mm = 1000.0 * sum_wa / static_cast<double>(n);
    }
    if (n_rr) e.root_relative_mm = 1000.0 * sum_rr / static_cast<double>(n_rr);
    return e;
  }
};

}  // namespace

StatusOr<EvalResult> Evaluate(const JointTrajectories3d& truth, const JointTrajectories3d& estimate) {
  GAITLIFT_RETURN_IF_ERROR(truth.Validate());
  GAITLIFT_RETURN_IF_ERROR(estimate.Validate());
  EvalResult r;
  r.frames_truth = truth.num_frames();
  r.frames_estimate = estimate.num_frames();
  r.units_differ = truth.normalised != estimate.normalised;
  std::vector<int> joints;
  for (int j = 0; j < kNumJoints; ++j) {
    if (j == JointIndex(Joint::kMidHip)) continue;
    if (truth.has_joint[j] && estimate.has_joint[j]) {
      joints.push_back(j);
      r.evaluated[j] = true;
    }
  }
  if (joints.empty()) return InvalidArgument("the two files have no joint columns in common");
  std::map<long long, size_t> est_index;
  for (size_t f = 0; f < estimate.num_frames(); ++f) est_index[estimate.frames[f]] = f;
  std::array<Accum, kNumJoints> per;
  Accum all;
  // Every compared pair, for the one rigid alignment of the whole sequence.
  std::vector<Eigen::Vector3d> pairs_t, pairs_e;
  std::vector<int> pairs_j;
  for (size_t ft = 0; ft < truth.num_frames(); ++ft) {
    const auto it = est_index.find(truth.frames[ft]);
    if (it == est_index.end()) continue;
    const size_t fe = it->second;
    ++r.frames_common;
    std::vector<int> both;
    for (int j : joints) {
      const bool in_t = !truth.positions[ft][j].array().isNaN().any();
      const bool in_e = !estimate.positions[fe][j].array().isNaN().any();
      if (in_t && !in_e) ++r.missing_in_estimate;
      if (in_e && !in_t) ++r.missing_in_truth;
      if (in_t && in_e) both.push_back(j);
    }
    if (both.empty()) continue;
    Eigen::Matrix3Xd T(3, both.size()), E(3, both.size());
    for (size_t k = 0; k < both.size(); ++k) {
      T.col(k) = truth.positions[ft][both[k]];
      E.col(k) = estimate.positions[fe][both[k]];
    }
    const Eigen::Matrix3Xd E_pa = Align(E, T);
    const Eigen::Vector3d root_t = Root(truth, ft), root_e = Root(estimate, fe);
    const bool roots = !root_t.array().isNaN().any() && !root_e.array().isNaN().any();
    for (size_t k = 0; k < both.size(); ++k) {
      pairs_t.push_back(T.col(k));
      pairs_e.push_back(E.col(k));
      pairs_j.push_back(both[k]);
      const double e = (E.col(k) - T.col(k)).norm();
      const double e_pa = (E_pa.col(k) - T.col(k)).norm();
      for (Accum* a : {&per[both[k]], &all}) {
        a->sum += e;
        a->sum_pa += e_pa;
        ++a->n;
        if (roots) {
          a->sum_rr += ((E.col(k) - root_e) - (T.col(k) - root_t)).norm();
          ++a->n_rr;
        }
      }
    }
  }
  if (r.frames_common == 0) {
    return InvalidArgument("the two files share no frame numbers (truth frames " +
                           std::to_string(truth.frames.front()) + ".." + std::to_string(truth.frames.back()) +
                           ", estimate " + std::to_string(estimate.frames.front()) + ".." +
                           std::to_string(estimate.frames.back()) + ")");
  }
  if (!pairs_t.empty()) {
    Eigen::Matrix3Xd T(3, pairs_t.size()), E(3, pairs_e.size());
    for (size_t k = 0; k < pairs_t.size(); ++k) {
      T.col(k) = pairs_t[k];
      E.col(k) = pairs_e[k];
    }
    Eigen::Matrix4d M = Eigen::Matrix4d::Identity();
    if (pairs_t.size() >= 3) M = Eigen::umeyama(E, T, false);
    else M.topRightCorner<3, 1>() = T.rowwise().mean() - E.rowwise().mean();
    for (size_t k = 0; k < pairs_t.size(); ++k) {
      const double e = (M.topLeftCorner<3, 3>() * E.col(k) + M.topRightCorner<3, 1>() - T.col(k)).norm();
      per[pairs_j[k]].sum_wa += e;
      all.sum_wa += e;
    }
  }
  for (int j : joints) r.per_joint[j] = per[j].Finish();
  r.overall = all.Finish();
  return r;
}

std::string FormatEvalTable(const EvalResult& r) {
  std::string out;
  auto row = [&](const std::string& name, const JointErrors& e) {
    char buf[160];
    std::snprintf(buf, sizeof buf, "%-8s %10.2f %14.2f %12.2f %12.2f %8zu\n", name.c_str(), e.mpjpe_mm,
                  e.root_relative_mm, e.pa_mpjpe_mm, e.wa_mpjpe_mm, e.count);
    out += buf;
  };
  out += "joint     MPJPE mm  root-rel. mm  PA-MPJPE mm  WA-MPJPE mm    count\n";
  for (int j = 0; j < kNumJoints; ++j) {
    if (r.evaluated[j]) row(std::string(kJointNames[j]), r.per_joint[j]);
  }
  row("overall", r.overall);
  out += "frames: truth " + std::to_string(r.frames_truth) + ", estimate " + std::to_string(r.frames_estimate) +
         ", common " + std::to_string(r.frames_common) + "; missing joint-frames: in estimate " +
         std::to_string(r.missing_in_estimate) + ", in truth " + std::to_string(r.missing_in_truth) + "\n";
  if (r.units_differ) out += "warning: one file is in normalised units and the other in metres; only PA-MPJPE is meaningful\n";
  return out;
}

std::string FormatEvalJson(const EvalResult& r) {
  auto to_json = [](const JointErrors& e) {
    nlohmann::json j;
    auto num = [](double v) { return std::isnan(v) ? nlohmann::json(nullptr) : nlohmann::json(v); };
    j["mpjpe_mm"] = num(e.mpjpe_mm);
    j["root_relative_mpjpe_mm"] = num(e.root_relative_mm);
    j["pa_mpjpe_mm"] = num(e.pa_mpjpe_mm);
    j["wa_mpjpe_mm"] = num(e.wa_mpjpe_mm);
    j["count"] = e.count;
    return j;
  };
  nlohmann::ordered_json j;
  j["overall"] = to_json(r.overall);
  nlohmann::ordered_json per = nlohmann::ordered_json::object();
  for (int k = 0; k < kNumJoints; ++k) {
    if (r.evaluated[k]) per[std::string(kJointNames[k])] = to_json(r.per_joint[k]);
  }
  j["per_joint"] = per;
  j["frames"] = {{"truth", r.frames_truth}, {"estimate", r.frames_estimate}, {"common", r.frames_common}};
  j["missing"] = {{"in_estimate", r.missing_in_estimate}, {"in_truth", r.missing_in_truth}};
  j["units_differ"] = r.units_differ;
  return j.dump(2) + "\n";
}

}  // namespace gaitlift::reconstruct
