// A camera nobody calibrated, estimated from the walk it filmed.
//
// A person's legs are rigid limbs seen at changing depths, their stance feet
// stand on one flat floor and gravity is vertical: the reconstruction of a
// walk fits its tracks best, with the walking priors met, when the camera's
// focal length, height over the floor, pitch and roll are right. The solver
// is run as it is for candidate cameras and the one of the lowest cost kept:
// a start from a level camera and the floor under its feet, then a search
// along each parameter in turn with parabolic steps; each parameter's
// uncertainty comes from the cost's curvature about the minimum.
//
// A walk at nearly constant depth does not hold the focal length (it trades
// against distance): it is then kept at the field of view given or assumed,
// and the estimate says so. The camera's own model is a CameraFamily: a
// later one (zoom, rolling shutter) adds its parameters and how a camera is
// made from them.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "gaitlift/camera/camera_model.h"
#include "gaitlift/reconstruct/leg_reconstructor.h"

namespace gaitlift::reconstruct {

// A camera model the search can estimate: named parameters, where they
// start and how far to look, and the camera they make. World: +Y up, floor
// at y = 0, the camera over the origin looking along +Z (its yaw is the
// world's heading, free).
class CameraFamily {
 public:
  virtual ~CameraFamily() = default;
  virtual int size() const = 0;
  virtual std::string name(int k) const = 0;
  virtual double step(int k) const = 0;                      // The search's first step.
  virtual double lower(int k) const = 0;
  virtual double upper(int k) const = 0;
  virtual camera::CameraModel Make(const std::vector<double>& p) const = 0;
};

// A pinhole (square pixels, principal point at the image's centre, no
// distortion) over the floor: log focal length (px), height (m), pitch down
// and roll (degrees).
class PinholeOverFloor final : public CameraFamily {
 public:
  PinholeOverFloor(int width_px, int height_px) : width_(width_px), height_(height_px) {}
  enum Parameter { kLogFocal = 0, kHeight = 1, kPitch = 2, kRoll = 3 };
  int size() const override { return 4; }
  std::string name(int k) const override;
  double step(int k) const override;
  double lower(int k) const override;
  double upper(int k) const override;
  camera::CameraModel Make(const std::vector<double>& p) const override;

 private:
  int width_, height_;
};

struct SelfCalibrationOptions {
  int image_width_px = 0, image_height_px = 0;
  std::optional<double> fov_deg;  // Horizontal field of view, if known (a hint).
  // Assumed without a hint: phones' and action cameras' main lenses see 60-80 degrees.
  double default_fov_deg = 65.0;
  double search_seconds = 20.0;   // The search solves at most this much of the walk.
  Status Validate() const;
};

struct CameraEstimate {
  camera::CameraModel camera;  // With extrinsics (the world above).
  double focal_px = 0, height_m = 0, pitch_deg = 0, roll_deg = 0;
  double focal_sigma_px = 0, height_sigma_m = 0, pitch_sigma_deg = 0, roll_sigma_deg = 0;
  bool focal_determined = true;    // False: held at the field of view given or assumed.
  int solves = 0;                  // Reconstructions the search ran.
  std::vector<std::string> notes;  // What the walk could not determine, and what to give instead.
  std::string Summary() const;     // One line of the estimates with their uncertainty.
};

// Estimates the camera that filmed `tracks` (pixels of an image of the
// given size). `solve` are the options the walk will be solved with (limb
// lengths or height, priors); the estimate's metric scale comes from them.
StatusOr<CameraEstimate> EstimateCamera(const Tracks2d& tracks, const LegReconstructorOptions& solve,
                                        const SelfCalibrationOptions& options, const ProgressCallback& progress = {});

}  // namespace gaitlift::reconstruct
