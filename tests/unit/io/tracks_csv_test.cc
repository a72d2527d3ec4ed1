#include "gaitlift/io/tracks_csv.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

namespace gaitlift::io {
namespace {

using ::testing::HasSubstr;

const char kHeader[] = "frame,time,LHip_x,LHip_y,LHip_conf,LKnee_x,LKnee_y,LKnee_conf\n";

TEST(TracksCsv, ReadsMissingCellsNanAndZeroConfidenceAsMissing) {
  const std::string text = std::string(kHeader) +
                           "0,0.0,100.5,200,0.9,110,300,1\n"
                           "1,0.033,,,,110,301,0\n"
                           "2,0.066,nan,nan,0.5,111,302,\n";
  std::vector<std::string> warnings;
  auto t = ParseTracksCsv(text, "t.csv", &warnings);
  ASSERT_TRUE(t.ok()) << t.status().message();
  ASSERT_EQ(t->num_frames(), 3u);
  EXPECT_TRUE(t->at(0, Joint::kLHip).valid());
  EXPECT_DOUBLE_EQ(t->at(0, Joint::kLHip).x_px, 100.5);
  EXPECT_DOUBLE_EQ(t->at(0, Joint::kLHip).confidence, 0.9);
  EXPECT_FALSE(t->at(1, Joint::kLHip).valid());
  EXPECT_FALSE(t->at(1, Joint::kLKnee).valid());  // confidence 0
  EXPECT_FALSE(t->at(2, Joint::kLHip).valid());   // nan
  EXPECT_TRUE(t->at(2, Joint::kLKnee).valid());   // empty confidence with a point
  EXPECT_TRUE(t->has_joint[JointIndex(Joint::kLHip)]);
  EXPECT_FALSE(t->has_joint[JointIndex(Joint::kRHip)]);
  EXPECT_TRUE(warnings.empty());
}

TEST(TracksCsv, ColumnsInAnyOrderUnknownColumnsWarnBomAndCrlf) {
  const std::string text =
      "\xEF\xBB\xBFLHip_y,extra,frame,LHip_x\r\n"
      "20,abc,5,10\r\n"
      "21,def,6,11\r\n";
  std::vector<std::string> warnings;
  auto t = ParseTracksCsv(text, "t.csv", &warnings);
  ASSERT_TRUE(t.ok()) << t.status().message();
  EXPECT_EQ(t->frames[1], 6);
  EXPECT_DOUBLE_EQ(t->at(1, Joint::kLHip).x_px, 11);
  EXPECT_DOUBLE_EQ(t->at(1, Joint::kLHip).y_px, 21);
  ASSERT_EQ(warnings.size(), 1u);
  EXPECT_THAT(warnings[0], HasSubstr("extra"));
}

TEST(TracksCsv, RoundTripsExactly) {
  Tracks2d t;
  t.Resize(2);
  t.has_joint[JointIndex(Joint::kRKnee)] = true;
  t.frames = {3, 4};
  t.times_s = {0.1, 1.0 / 3.0};
  t.at(0, Joint::kRKnee) = {1.0 / 7.0, 479.25, 1.0};
  auto back = ParseTracksCsv(FormatTracksCsv(t), "x", nullptr);
  ASSERT_TRUE(back.ok()) << back.status().message();
  EXPECT_EQ(back->at(0, Joint::kRKnee).x_px, 1.0 / 7.0);
  EXPECT_EQ(back->times_s[1], 1.0 / 3.0);
  EXPECT_FALSE(back->at(1, Joint::kRKnee).valid());
}

struct BadCase {
  const char* text;
  const char* expect;
};

void PrintTo(const BadCase& b, std::ostream* os) { *os << b.expect; }
class TracksCsvBad : public ::testing::TestWithParam<BadCase> {};

TEST_P(TracksCsvBad, NamesFileLineAndWhatWasExpected) {
  auto t = ParseTracksCsv(GetParam().text, "bad.csv", nullptr);
  ASSERT_FALSE(t.ok());
  EXPECT_EQ(t.status().code(), StatusCode::kInvalidArgument);
  EXPECT_THAT(t.status().message(), HasSubstr("bad.csv"));
  EXPECT_THAT(t.status().message(), HasSubstr(GetParam().expect));
}

INSTANTIATE_TEST_SUITE_P(
    Cases, TracksCsvBad,
    ::testing::Values(BadCase{"", "empty"}, BadCase{"frame,LHip_x,LHip_y\n", "no data rows"},
                      BadCase{"LHip_x,LHip_y\n1,2\n", "no 'frame' column"},
                      BadCase{"frame,foo\n1,2\n", "no joint columns"},
                      BadCase{"frame,LHip_x\n1,2\n", "LHip_y"},
                      BadCase{"frame,LHip_x,LHip_y\n1,2\n", "line 2: has 2 cells, expected 3"},
                      BadCase{"frame,LHip_x,LHip_y\n1,0,033,5\n", "comma decimal"},
                      BadCase{"frame,LHip_x,LHip_y\n1,abc,5\n", "line 2, column LHip_x: 'abc' is not a number"},
                      BadCase{"frame,LHip_x,LHip_y\n1,inf,5\n", "not finite"},
                      BadCase{"frame,LHip_x,LHip_y\n2,1,5\n1,1,5\n", "line 3, column frame: frame 1 does not follow frame 2"},
                      BadCase{"frame,LHip_x,LHip_y\n1,1,5\n1,1,5\n", "does not follow"},
                      BadCase{"frame,time,LHip_x,LHip_y\n1,0.5,1,5\n2,0.5,1,5\n", "column time: time 0.5 s does not increase"},
                      BadCase{"frame,LHip_x,LHip_y\n1.5,1,5\n", "not a whole frame number"},
                      BadCase{"frame,LHip_x,LHip_y,LHip_conf\n1,1,5,1.5\n", "outside 0..1"},
                      BadCase{"frame,LHip_x,LHip_y\n1,1,\n", "only one coordinate"},
                      BadCase{"frame,LHip_x,LHip_x,LHip_y\n1,1,1,1\n", "appears twice"}));

TEST(JointsCsv, RoundTripsWithQuality) {
  JointTrajectories3d j;
  j.Resize(2);
  j.frames = {0, 1};
  j.times_s = {0.0, 0.5};
  j.has_joint[JointIndex(Joint::kLAnkle)] = true;
  j.at(0, Joint::kLAnkle) = Eigen::Vector3d(0.1, 0.2, 1.0 / 3.0);
  j.quality.resize(2);
  j.quality[0] = {0.25, 3, 1u << JointIndex(Joint::kLAnkle)};
  auto back = ParseJointsCsv(FormatJointsCsv(j), "j.csv", nullptr);
  ASSERT_TRUE(back.ok()) << back.status().message();
  EXPECT_EQ(back->at(0, Joint::kLAnkle), j.at(0, Joint::kLAnkle));
  EXPECT_TRUE(back->at(1, Joint::kLAnkle).array().isNaN().all());
  ASSERT_EQ(back->quality.size(), 2u);
  EXPECT_EQ(back->quality[0].plane_id, 3);
  EXPECT_EQ(back->quality[0].filled_mask, 1u << JointIndex(Joint::kLAnkle));
}

TEST(JointsCsv, RejectsPartialPositions) {
  auto j = ParseJointsCsv("frame,LHip_x,LHip_y,LHip_z\n0,1,2,\n", "j.csv", nullptr);
  ASSERT_FALSE(j.ok());
  EXPECT_THAT(j.status().message(), HasSubstr("j.csv: line 2"));
  EXPECT_THAT(j.status().message(), HasSubstr("2 of 3 coordinates"));
}

TEST(JointsCsv, RoundTripsFootContacts) {
  JointTrajectories3d j;
  j.Resize(3);
  j.has_joint[JointIndex(Joint::kLHip)] = true;
  for (size_t f = 0; f < 3; ++f) {
    j.frames[f] = static_cast<long long>(f);
    j.at(f, Joint::kLHip) = Eigen::Vector3d(0.1 * f, 0.9, 0);
  }
  j.contact = {{true, false}, {true, true}, {false, true}};
  const std::string text = FormatJointsCsv(j);
  EXPECT_THAT(text, HasSubstr(",contact_l,contact_r\n"));
  std::vector<std::string> warnings;
  auto back = ParseJointsCsv(text, "j.csv", &warnings);
  ASSERT_TRUE(back.ok()) << back.status().message();
  EXPECT_TRUE(warnings.empty());
  EXPECT_EQ(back->contact, j.contact);
  auto bad = ParseJointsCsv("frame,LHip_x,LHip_y,LHip_z,contact_l,contact_r\n0,1,2,3,1,yes\n", "j.csv", nullptr);
  ASSERT_FALSE(bad.ok());
  EXPECT_THAT(bad.status().message(), HasSubstr("'yes' is not 0 or 1"));
  auto half = ParseJointsCsv("frame,LHip_x,LHip_y,LHip_z,contact_l\n0,1,2,3,1\n", "j.csv", nullptr);
  ASSERT_FALSE(half.ok());
  EXPECT_THAT(half.status().message(), HasSubstr("contact_l without contact_r"));
}

}  // namespace
}  // namespace gaitlift::io
