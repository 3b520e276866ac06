// The station file that teach-in makes: the template station with its [[bolt]]s
// replaced by the taught ones, in teach order, and [sequence] in the same order.
// Torque, Pset and tolerance come from the template's bolt of the same id (a
// re-teach keeps them); a new id gets `defaults`.
#pragma once

#include <fastrack/config/station.hpp>
#include <fastrack/fusion/tracker.hpp>
#include <fastrack/teach/bolt_teacher.hpp>

#include <memory>
#include <string>
#include <utility>
#include <vector>

namespace fastrack::teach {

struct NamedBolt {
  std::string id;
  TaughtBolt taught;
};

/// Every bolt of `taught` replaces the station's: [[bolt]] and [sequence] in teach order.
config::Station taught_station(const config::Station& station, const std::vector<NamedBolt>& taught,
                               const config::Bolt& defaults);
/// Re-teaching: only the bolts named in `taught` move; the others, and the sequence, stay.
config::Station reteach(const config::Station& station, const std::vector<NamedBolt>& taught);

/// The station the tracker runs on while teaching: no bolts, no sequence (a bolt
/// correction would pull the tip to where the old file says the bolt is).
config::Station tracking_only(const config::Station& station);
/// The tracker a teach-in runs (fastrack teach, and stationd's page alongside its own):
/// the station's on tracking_only(station), from the holder where there is one.
std::unique_ptr<fusion::Tracker> teach_tracker(const config::Station& station,
                                               const std::string& name = {}, int particles = 0);

} // namespace fastrack::teach
