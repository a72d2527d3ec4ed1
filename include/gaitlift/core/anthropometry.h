// Body proportions, as fractions of the standing height H, from Winter,
// "Biomechanics and Motor Control of Human Movement", 4th ed. (Wiley 2009),
// Fig. 4.1 (segment lengths after Drillis and Contini). The one place they are
// written: the solver's start values and priors, --height, and the avatar's
// upper body all read them here.
#pragma once

namespace gaitlift::anthropometry {

inline constexpr double kThighPerHeight = 0.245;        // Hip joint to knee.
inline constexpr double kShankPerHeight = 0.246;        // Knee to ankle.
inline constexpr double kLegPerHeight = 0.491;          // Hip joint to ankle: the two above (exactly, in doubles too).
inline constexpr double kAnkleHeightPerHeight = 0.039;  // Ankle joint above the floor.
inline constexpr double kFootLengthPerHeight = 0.152;
inline constexpr double kHipWidthPerHeight = 0.191;  // The pelvis's breadth.

// Upper body (the avatar's rest pose; its legs come from the fit). The arm's
// three segments are Fig. 4.1's; the split of hip joint to head top into
// spine, neck and head is ours, to Fig. 4.1's spans within a few hundredths.
inline constexpr double kPelvisToLowerSpinePerHeight = 0.06;
inline constexpr double kSpineSegmentPerHeight = 0.09;  // Each of two.
inline constexpr double kSpineToNeckPerHeight = 0.10;
inline constexpr double kNeckToHeadPerHeight = 0.05;
inline constexpr double kHeadPerHeight = 0.13;
inline constexpr double kShoulderOutPerHeight = 0.03, kShoulderUpPerHeight = 0.07;
inline constexpr double kClavicleToArmPerHeight = 0.10;
inline constexpr double kUpperArmPerHeight = 0.186;
inline constexpr double kForearmPerHeight = 0.146;
inline constexpr double kHandPerHeight = 0.108;

static_assert(kThighPerHeight + kShankPerHeight == kLegPerHeight);

}  // namespace gaitlift::anthropometry
