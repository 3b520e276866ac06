// Guided six-face calibration for a live IMU ("face 3 of 6 — hold still —
// captured"): a pure state machine fed ImuSamples that says what to tell the
// person holding the sensor. It finds the poses the same way as a recording
// (fusion::CalibrationPoseFinder: 2 s below the noise level) and asks for a
// new face until it has enough distinct ones.
#pragma once

#include <fastrack/fusion/calibration/calibration_pose_finder.hpp>

#include <optional>
#include <string>
#include <vector>

namespace fastrack::calibrate {

enum class GuidePrompt {
  TurnToFace, ///< put the sensor on a new face
  HoldStill,  ///< the sensor is settling on a face
  Captured,   ///< a face was captured
  SameFace,   ///< this face was captured before: turn to another
  Done,       ///< enough faces
};

struct GuideMessage {
  GuidePrompt prompt = GuidePrompt::TurnToFace;
  int face = 1;     ///< the face being asked for / just captured (1-based)
  int faces = 6;    ///< faces wanted
  std::string text; ///< what to show, e.g. "face 3 of 6: hold still"
};

struct CalibrationGuideParams {
  fusion::CalibrationPoseFinderParams finder{};
  int faces = 6;              ///< poses to capture (≥ 6; ≥ 9 also allows the 9-parameter model)
  double new_face_deg = 30.0; ///< a captured pose this close to an earlier one is the same face
  double settle_s = 0.3;      ///< still this long before "hold still" is shown, s
};

class CalibrationGuide {
public:
  explicit CalibrationGuide(const CalibrationGuideParams& params = {});

  /// Returns a message when there is something new to say.
  std::optional<GuideMessage> update(const ImuSample& sample);
  /// The first prompt, before any sample.
  GuideMessage start() const;

  bool done() const { return done_; }
  const std::vector<fusion::CalibrationPose>& captured() const { return captured_; }

private:
  GuideMessage message(GuidePrompt prompt) const;

  CalibrationGuideParams params_;
  fusion::CalibrationPoseFinder finder_;
  std::vector<fusion::CalibrationPose> captured_;
  GuidePrompt last_ = GuidePrompt::TurnToFace;
  bool waiting_for_motion_ = false; ///< after a capture: the face must be left first
  bool done_ = false;
};

const char* to_string(GuidePrompt prompt);

} // namespace fastrack::calibrate
