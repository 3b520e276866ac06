#include <fastrack/interlock/events.hpp>

namespace fastrack::interlock {

const char* to_string(EventKind k) {
  switch (k) {
  case EventKind::CycleStarted:
    return "CycleStarted";
  case EventKind::CycleCompleted:
    return "CycleCompleted";
  case EventKind::CycleAborted:
    return "CycleAborted";
  case EventKind::PsetRequested:
    return "PsetRequested";
  case EventKind::PsetConfirmed:
    return "PsetConfirmed";
  case EventKind::Enabled:
    return "Enabled";
  case EventKind::Disabled:
    return "Disabled";
  case EventKind::RundownStarted:
    return "RundownStarted";
  case EventKind::FasteningResult:
    return "FasteningResult";
  case EventKind::Reworked:
    return "Reworked";
  case EventKind::Blocked:
    return "Blocked";
  case EventKind::Alarm:
    return "Alarm";
  case EventKind::AlarmAcknowledged:
    return "AlarmAcknowledged";
  case EventKind::Fault:
    return "Fault";
  case EventKind::FaultCleared:
    return "FaultCleared";
  case EventKind::BoltSkipped:
    return "BoltSkipped";
  case EventKind::LateWarning:
    return "LateWarning";
  case EventKind::AnchorNeeded:
    return "AnchorNeeded";
  case EventKind::Anchored:
    return "Anchored";
  }
  return "?";
}

const char* to_string(DisableReason r) {
  switch (r) {
  case DisableReason::None:
    return "none";
  case DisableReason::NoCycle:
    return "no cycle";
  case DisableReason::Alarm:
    return "alarm";
  case DisableReason::Fault:
    return "fault";
  case DisableReason::ToolNotReady:
    return "tool not ready";
  case DisableReason::PsetPending:
    return "pset pending";
  case DisableReason::ResultHold:
    return "result hold";
  case DisableReason::NotAtDueBolt:
    return "not at due bolt";
  case DisableReason::AngleOutOfTolerance:
    return "angle out of tolerance";
  case DisableReason::Ambiguous:
    return "ambiguous";
  case DisableReason::LeaveAfterNok:
    return "NOK: leave the bolt before the retry";
  case DisableReason::AnchorPending:
    return "resumed: re-seat the tool";
  }
  return "?";
}

const char* to_string(FaultKind f) {
  switch (f) {
  case FaultKind::None:
    return "none";
  case FaultKind::ImuStale:
    return "IMU stale";
  case FaultKind::BalancerStale:
    return "balancer stale";
  case FaultKind::ToolLinkStale:
    return "tool link stale";
  case FaultKind::ToolLinkError:
    return "tool link error";
  case FaultKind::TrackerInvalid:
    return "tracker invalid";
  case FaultKind::TrackerDiverged:
    return "tracker diverged";
  case FaultKind::ConfigMismatch:
    return "config mismatch";
  case FaultKind::ToolFault:
    return "tool fault";
  case FaultKind::ResultMissing:
    return "result missing";
  case FaultKind::HeadingUnobserved:
    return "tracker invalid: heading unobserved (turned without translation)";
  }
  return "?";
}

const char* to_string(AlarmKind a) {
  switch (a) {
  case AlarmKind::None:
    return "none";
  case AlarmKind::NokLimit:
    return "NOK limit";
  case AlarmKind::Bypass:
    return "fastening while disabled";
  case AlarmKind::RunningDisabled:
    return "tool ran while disabled";
  }
  return "?";
}

const char* to_string(CycleSource s) {
  switch (s) {
  case CycleSource::None:
    return "none";
  case CycleSource::Holder:
    return "holder";
  case CycleSource::Command:
    return "command";
  case CycleSource::Resume:
    return "resume";
  case CycleSource::Sequence:
    return "sequence";
  }
  return "?";
}

} // namespace fastrack::interlock
