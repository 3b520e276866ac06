// [operator_errors]: one cycle's steps drawn from the scenario's error rates, so
// every seed gives another operator who gets other things wrong.
#pragma once

#include <fastrack/config/station.hpp>
#include <fastrack/sim/scenario.hpp>

#include <random>
#include <vector>

namespace fastrack::sim {

/// The steps of one cycle through `station`'s sequence: before each due bolt the
/// errors the rates draw (shuffled), then its rundown, NOK and retried up to
/// `station.interlock.nok_retries` times (one more NOK would be the NokLimit
/// alarm, which needs a person to acknowledge it); the tool goes home at the end.
std::vector<ScenarioStep> draw_operator_errors(const config::Station& station,
                                               const OperatorErrorRates& rates,
                                               std::mt19937_64& rng);

} // namespace fastrack::sim
