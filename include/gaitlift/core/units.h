// Angle units. Options, files and messages speak degrees (`_deg`); the maths
// speaks radians (`_rad`). Every conversion goes through these two, written
// as deg * pi / 180 (that order: the same doubles as the hand-written form).
#pragma once

#include <numbers>

namespace gaitlift {

constexpr double DegToRad(double deg) { return deg * std::numbers::pi / 180.0; }
constexpr double RadToDeg(double rad) { return rad * 180.0 / std::numbers::pi; }

}  // namespace gaitlift
