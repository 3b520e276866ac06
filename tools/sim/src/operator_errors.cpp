#include <fastrack/sim/operator_errors.hpp>

#include <algorithm>
#include <string>

namespace fastrack::sim {

namespace {

class ErrorDraw {
public:
  ErrorDraw(const OperatorErrorRates& rates, std::mt19937_64& rng, int line)
      : rates_(rates)
      , rng_(rng)
      , line_(line) {}

  bool happens(double p) { return p > 0.0 && uniform(0.0, 1.0) < p; }
  double uniform(double a, double b) { return std::uniform_real_distribution<double>(a, b)(rng_); }
  template <class T>
  const T& pick(const std::vector<T>& items) {
    std::uniform_int_distribution<std::size_t> d(0, items.size() - 1);
    return items[d(rng_)];
  }
  std::mt19937_64& rng() { return rng_; }

  ScenarioStep step(StepAction action, std::string bolt = {}) const {
    ScenarioStep s;
    s.action = action;
    s.bolt = std::move(bolt);
    s.line = line_; // errors in a drawn step point at [operator_errors]
    return s;
  }

  const OperatorErrorRates& rates() const { return rates_; }

private:
  const OperatorErrorRates& rates_;
  std::mt19937_64& rng_;
  int line_;
};

} // namespace

std::vector<ScenarioStep> draw_operator_errors(const config::Station& station,
                                               const OperatorErrorRates& rates,
                                               std::mt19937_64& rng) {
  ErrorDraw draw(rates, rng, rates.line);
  const std::vector<std::string>& sequence = station.sequence;
  std::vector<std::string> outside;
  for (const auto& b : station.bolts) {
    if (std::find(sequence.begin(), sequence.end(), b.id) == sequence.end()) {
      outside.push_back(b.id);
    }
  }
  std::vector<std::string> all;
  for (const auto& b : station.bolts) {
    all.push_back(b.id);
  }

  std::vector<ScenarioStep> steps;
  for (std::size_t due = 0; due < sequence.size(); ++due) {
    std::vector<ScenarioStep> errors;
    if (due > 0 && draw.happens(rates.retry_done)) {
      // Half the time the bolt just done (the operator missed the OK lamp), else any done one.
      const std::vector<std::string> done(sequence.begin(),
                                          sequence.begin() + static_cast<std::ptrdiff_t>(due));
      const std::string& bolt = draw.happens(0.5) ? done.back() : draw.pick(done);
      errors.push_back(draw.step(StepAction::Attempt, bolt));
    }
    if (due + 1 < sequence.size() && draw.happens(rates.skip_ahead)) {
      const std::vector<std::string> later(sequence.begin() + static_cast<std::ptrdiff_t>(due + 1),
                                           sequence.end());
      errors.push_back(draw.step(StepAction::Attempt, draw.pick(later)));
    }
    if (!outside.empty() && draw.happens(rates.outside_sequence)) {
      errors.push_back(draw.step(StepAction::Attempt, draw.pick(outside)));
    }
    if (draw.happens(rates.shake)) {
      ScenarioStep s = draw.step(StepAction::Shake);
      s.duration = draw.uniform(1.5, 3.0);
      s.amplitude_m = draw.uniform(0.01, 0.04);
      s.frequency_hz = draw.uniform(3.0, 6.0);
      errors.push_back(s);
    }
    if (draw.happens(rates.freerun)) {
      // Above some bolt (hover_m over it, outside every tolerance) or wherever the tool is.
      ScenarioStep s = draw.step(StepAction::FreeRun, draw.happens(0.5) ? draw.pick(all) : "");
      s.duration = draw.uniform(1.0, 2.5);
      errors.push_back(s);
    }
    std::shuffle(errors.begin(), errors.end(), draw.rng());
    steps.insert(steps.end(), errors.begin(), errors.end());

    for (int nok = 0; nok < station.interlock.nok_retries && draw.happens(rates.nok); ++nok) {
      ScenarioStep s = draw.step(StepAction::Fasten, sequence[due]);
      s.result_ok = false;
      steps.push_back(s);
    }
    steps.push_back(draw.step(StepAction::Fasten, sequence[due]));
  }
  steps.push_back(draw.step(StepAction::Home));
  return steps;
}

} // namespace fastrack::sim
