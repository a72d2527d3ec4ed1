#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>

#include "gaitlift/io/bvh_document.h"
#include "test_config.h"

namespace gaitlift::io::bvh {
namespace {

using ::testing::HasSubstr;

const std::string kGood =
    "HIERARCHY\n"
    "ROOT Hips\n{\n  OFFSET 0 0 0\n  CHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation\n"
    "  JOINT Knee\n  {\n    OFFSET 0 -40 0\n    CHANNELS 3 Zrotation Xrotation Yrotation\n"
    "    End Site\n    {\n      OFFSET 0 -40 0\n    }\n  }\n}\n"
    "MOTION\nFrames: 2\nFrame Time: 0.0333333333\n"
    "0 90 0 0 0 0 0 0 0\n"
    "1 90 0 0 0 0 90 0 0\n";

TEST(BvhReader, ReadsHierarchyAndMotion) {
  auto doc = ParseBvh(kGood, "g.bvh");
  ASSERT_TRUE(doc.ok()) << doc.status().message();
  ASSERT_EQ(doc->joints.size(), 2u);
  EXPECT_EQ(doc->joints[1].parent, 0);
  EXPECT_EQ(doc->num_channels, 9);
  EXPECT_EQ(doc->num_frames, 2);
  ASSERT_TRUE(doc->joints[1].end_site);
  std::vector<Eigen::Isometry3d> world;
  GlobalTransforms(*doc, 1, PositionReading::kAddToOffset, &world);
  // Knee rotated 90 deg about Z: the end site is at +x from the knee.
  const Eigen::Vector3d end = world[1] * *doc->joints[1].end_site;
  EXPECT_NEAR(end.x(), 1 + 40, 1e-9);
  EXPECT_NEAR(end.y(), 90 - 40, 1e-9);
}

TEST(BvhReader, AcceptsCrlfLowercaseAndBraceOnTheRootLine) {
  std::string t = kGood;
  t.replace(t.find("ROOT Hips\n{"), 11, "root Hips {");
  std::string crlf;
  for (char c : t) crlf += c == '\n' ? std::string("\r\n") : std::string(1, c);
  auto doc = ParseBvh(crlf, "c.bvh");
  ASSERT_TRUE(doc.ok()) << doc.status().message();
  EXPECT_EQ(doc->joints[0].name, "Hips");
}

struct Bad {
  std::string from, to, expect;
};
void PrintTo(const Bad& b, std::ostream* os) { *os << b.expect; }
class BvhBad : public ::testing::TestWithParam<Bad> {};

TEST_P(BvhBad, FailsWithLineAndReason) {
  std::string t = kGood;
  const Bad& b = GetParam();
  if (b.from == "^") {
    t = b.to + t;
  } else {
    const size_t p = t.find(b.from);
    ASSERT_NE(p, std::string::npos);
    t.replace(p, b.from.size(), b.to);
  }
  auto doc = ParseBvh(t, "bad.bvh");
  ASSERT_FALSE(doc.ok());
  EXPECT_THAT(doc.status().message(), HasSubstr("bad.bvh: line"));
  EXPECT_THAT(doc.status().message(), HasSubstr(b.expect));
}

INSTANTIATE_TEST_SUITE_P(
    FormatsMdCases, BvhBad,
    ::testing::Values(Bad{"^", "\xEF\xBB\xBF", "byte-order mark"},
                      Bad{"Frames: 2", "Frames: 3", "says 3 but only 2"},
                      Bad{"Frames: 2", "Frames: 2000000000", "more than the limit"},
                      Bad{"Frames: 2", "Frames: -1", "must be a whole number >= 1"},
                      Bad{"Frames: 2", "Frames: 0", "must be a whole number >= 1"},
                      Bad{"1 90 0 0 0 0 90 0 0", "1 90 0 0 0 0 90 0", "has 8 values, expected 9"},
                      Bad{"1 90 0 0 0 0 90 0 0", "1 90 0 0 nan 0 90 0 0", "not a finite number"},
                      Bad{"Frame Time: 0.0333333333", "Frame Time: 0", "must be a number of seconds > 0"},
                      Bad{"Frame Time: 0.0333333333", "Frame Time: 0,033", "must be a number of seconds > 0"},
                      Bad{"JOINT Knee", "JOINT Hips", "used twice"},
                      Bad{"OFFSET 0 -40 0\n    CHANNELS", "OFFSET 0 -40,5 0\n    CHANNELS", "not a finite number"},
                      Bad{"Zrotation Xrotation Yrotation\n    End", "Zrotation Xrotation Wrotation\n    End", "unknown channel"},
                      Bad{"MOTION", "", "expected MOTION before"},
                      Bad{"HIERARCHY", "HIERARCH", "expected the keyword HIERARCHY"}));

// Every motion capture file the tests have (tests/data, and ../shared/data when present).
TEST(BvhReader, ReadsEveryMocapFileOfTheTestData) {
  int n = 0;
  for (const char* root : {GAITLIFT_REPO_DATA_DIR, GAITLIFT_SHARED_DATA_DIR}) {
    const std::filesystem::path dir = std::filesystem::path(root) / "mocap";
    std::error_code ec;
    if (!std::filesystem::is_directory(dir, ec)) continue;
    for (const auto& e : std::filesystem::directory_iterator(dir)) {
      if (e.path().extension() != ".bvh") continue;
      auto doc = ReadBvh(e.path().string());
      ASSERT_TRUE(doc.ok()) << doc.status().message();
      EXPECT_GT(doc->num_frames, 50);
      ++n;
    }
  }
  EXPECT_GE(n, 3);
}

TEST(BvhReader, RejectsAbsurdDepth) {
  std::string t = "HIERARCHY\nROOT J0\n{\nOFFSET 0 0 0\nCHANNELS 0\n";
  for (int i = 1; i < 300; ++i) t += "JOINT J" + std::to_string(i) + "\n{\nOFFSET 0 1 0\nCHANNELS 0\n";
  auto doc = ParseBvh(t, "deep.bvh");
  ASSERT_FALSE(doc.ok());
  EXPECT_THAT(doc.status().message(), HasSubstr("deeper than"));
}

}  // namespace
}  // namespace gaitlift::io::bvh
