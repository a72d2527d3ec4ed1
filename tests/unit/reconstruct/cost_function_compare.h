// Checks a hand-made Ceres cost function against a reference (Ceres's
// autodiff over every parameter): same residuals, same Jacobian blocks (to
// rounding), every Jacobian entry written, zero columns where it says it
// does not depend on an entry, and the same again without
// Jacobians and with one block held constant (no Jacobian asked for it).
#pragma once

#include <ceres/ceres.h>
#include <gtest/gtest.h>

#include <vector>

#include "least_squares.h"

namespace gaitlift::reconstruct::model {

inline void ExpectSameAsReference(const ceres::CostFunction& reference, const ceres::CostFunction& narrow,
                                  const std::vector<const double*>& params) {
  const std::vector<int32_t>& sizes = reference.parameter_block_sizes();
  ASSERT_EQ(sizes, narrow.parameter_block_sizes());
  ASSERT_EQ(reference.num_residuals(), narrow.num_residuals());
  ASSERT_EQ(params.size(), sizes.size());
  ASSERT_GE(sizes.size(), 2u);
  const int rows = reference.num_residuals();
  std::vector<std::vector<double>> ja(sizes.size()), jb(sizes.size());
  std::vector<double*> pa, pb;
  for (size_t i = 0; i < sizes.size(); ++i) {
    ja[i].assign(rows * sizes[i], 0);
    jb[i].assign(rows * sizes[i], 7);  // Every entry must be written.
    pa.push_back(ja[i].data());
    pb.push_back(jb[i].data());
  }
  std::vector<double> ra(rows), rb(rows), rc(rows);
  ASSERT_TRUE(reference.Evaluate(params.data(), ra.data(), pa.data()));
  ASSERT_TRUE(narrow.Evaluate(params.data(), rb.data(), pb.data()));
  for (int r = 0; r < rows; ++r) EXPECT_NEAR(ra[r], rb[r], 1e-12) << r;
  for (size_t i = 0; i < sizes.size(); ++i) {
    for (size_t e = 0; e < ja[i].size(); ++e) EXPECT_NEAR(ja[i][e], jb[i][e], 1e-9) << "block " << i << " entry " << e;
  }
  // Columns the cost says it does not depend on are zero in the reference.
  if (const auto* depends = dynamic_cast<const DependsOnEntries*>(&narrow)) {
    for (size_t i = 0; i < sizes.size(); ++i) {
      const uint32_t used = depends->UsedEntries(static_cast<int>(i));
      for (int c = 0; c < sizes[i]; ++c) {
        if (used >> c & 1u) continue;
        for (int r = 0; r < rows; ++r) EXPECT_EQ(ja[i][r * sizes[i] + c], 0.0) << "block " << i << " entry " << c;
      }
    }
  }
  ASSERT_TRUE(narrow.Evaluate(params.data(), rc.data(), nullptr));
  for (int r = 0; r < rows; ++r) EXPECT_NEAR(ra[r], rc[r], 1e-12) << r;
  jb[0].assign(jb[0].size(), 7);
  pb[1] = nullptr;
  ASSERT_TRUE(narrow.Evaluate(params.data(), rc.data(), pb.data()));
  for (size_t e = 0; e < ja[0].size(); ++e) EXPECT_NEAR(ja[0][e], jb[0][e], 1e-9) << "block 0 with block 1 constant";
}

}  // namespace gaitlift::reconstruct::model
