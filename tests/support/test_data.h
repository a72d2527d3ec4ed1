// Test data as the tests see it: tests/data/ first (what the repository may
// carry), then ../shared/data/ beside the checkout (what it may not: the
// Bandai-Namco and SFU clips). See tests/data/PROVENANCE.md.
#pragma once

#include <gtest/gtest.h>

#include <filesystem>
#include <string>

#include "test_config.h"

namespace gaitlift::test {

// The file at `relative` (e.g. "mocap/cmu_ccrig_002_01.bvh") under the first
// root that holds it; "" when neither does.
inline std::string DataFile(const std::string& relative) {
  for (const char* root : {GAITLIFT_REPO_DATA_DIR, GAITLIFT_SHARED_DATA_DIR}) {
    const std::filesystem::path p = std::filesystem::path(root) / relative;
    std::error_code ec;
    if (std::filesystem::exists(p, ec)) return p.string();
  }
  return {};
}

}  // namespace gaitlift::test

// Skips the running test, with one line, when `relative` is in neither root.
#define GAITLIFT_SKIP_WITHOUT_DATA(relative)                                                        \
  do {                                                                                              \
    if (::gaitlift::test::DataFile(relative).empty()) {                                             \
      GTEST_SKIP() << (relative) << ": not in tests/data (not redistributable) and ../shared/data " \
                   << "is absent";                                                                  \
    }                                                                                               \
  } while (0)
