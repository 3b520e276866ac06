// The guided calibration's state machine.
#include <fastrack/calibrate/calibration_guide.hpp>

#include <stdexcept>

namespace fastrack::calibrate {

const char* to_string(GuidePrompt prompt) {
  switch (prompt) {
  case GuidePrompt::TurnToFace:
    return "turn";
  case GuidePrompt::HoldStill:
    return "hold";
  case GuidePrompt::Captured:
    return "captured";
  case GuidePrompt::SameFace:
    return "same-face";
  case GuidePrompt::Done:
    return "done";
  }
  return "?";
}

CalibrationGuide::CalibrationGuide(const CalibrationGuideParams& params)
    : params_(params)
    , finder_(params.finder) {
  if (params_.faces < 6) {
    throw std::invalid_argument("calibration guide: at least 6 faces");
  }
  captured_.reserve(static_cast<std::size_t>(params_.faces));
}

GuideMessage CalibrationGuide::message(GuidePrompt prompt) const {
  GuideMessage m;
  m.prompt = prompt;
  m.faces = params_.faces;
  const int count = static_cast<int>(captured_.size());
  m.face = prompt == GuidePrompt::Captured ? count : count + 1;
  const std::string of = "face " + std::to_string(m.face) + " of " + std::to_string(m.faces);
  switch (prompt) {
  case GuidePrompt::TurnToFace:
    m.text = of + ": put the sensor on a new face";
    break;
  case GuidePrompt::HoldStill:
    m.text = of + ": hold still";
    break;
  case GuidePrompt::Captured:
    m.text = of + ": captured";
    break;
  case GuidePrompt::SameFace:
    m.text = of + ": this face is done already, turn to another";
    break;
  case GuidePrompt::Done:
    m.face = count;
    m.text = "all " + std::to_string(count) + " faces captured";
    break;
  }
  return m;
}

GuideMessage CalibrationGuide::start() const {
  return message(GuidePrompt::TurnToFace);
}

std::optional<GuideMessage> CalibrationGuide::update(const ImuSample& sample) {
  if (done_) {
    return std::nullopt;
  }
  finder_.update(sample);
  const double rate = params_.finder.rate_hz;
  auto say = [&](GuidePrompt p) -> std::optional<GuideMessage> {
    if (p == last_) {
      return std::nullopt;
    }
    last_ = p;
    return message(p);
  };

  if (waiting_for_motion_) {
    // Quiet until the sensor leaves the face it was captured (or refused) on.
    if (!finder_.in_pose()) {
      waiting_for_motion_ = false;
      return say(GuidePrompt::TurnToFace);
    }
    return std::nullopt;
  }
  if (finder_.in_pose()) {
    fusion::CalibrationPose pose;
    pose.mean_accel = finder_.state().sum_accel / static_cast<double>(finder_.state().open.samples);
    pose.mean_gyro = finder_.state().sum_gyro / static_cast<double>(finder_.state().open.samples);
    pose.samples = finder_.state().open.samples;
    pose.t_begin = finder_.state().open.t_begin;
    pose.t_end = sample.t;
    for (const auto& c : captured_) {
      if (fusion::pose_separation_deg(c.mean_accel, pose.mean_accel) < params_.new_face_deg) {
        waiting_for_motion_ = true;
        last_ = GuidePrompt::SameFace;
        return message(GuidePrompt::SameFace);
      }
    }
    captured_.push_back(pose);
    waiting_for_motion_ = true;
    last_ = GuidePrompt::Captured;
    GuideMessage m = message(GuidePrompt::Captured);
    if (static_cast<int>(captured_.size()) >= params_.faces) {
      done_ = true;
      m.text += "; " + message(GuidePrompt::Done).text;
    }
    return m;
  }
  if (finder_.still_samples() >= static_cast<std::size_t>(params_.settle_s * rate)) {
    return say(GuidePrompt::HoldStill);
  }
  if (finder_.still_samples() == 0) {
    return say(GuidePrompt::TurnToFace);
  }
  return std::nullopt;
}

} // namespace fastrack::calibrate
