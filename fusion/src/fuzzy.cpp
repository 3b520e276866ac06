// Mamdani fuzzy inference without allocation.
#include <fastrack/fusion/fuzzy.hpp>

#include <algorithm>
#include <stdexcept>

namespace fastrack::fusion {

double Membership::operator()(double x) const {
  if (x < a) {
    return left_open() ? 1.0 : 0.0;
  }
  if (x > d) {
    return right_open() ? 1.0 : 0.0;
  }
  if (x < b) {
    return (x - a) / (b - a);
  }
  if (x <= c) {
    return 1.0;
  }
  return (d - x) / (d - c);
}

FuzzyEngine::FuzzyEngine(std::size_t inputs, double out_min, double out_max,
                         Conjunction conjunction, Implication implication)
    : inputs_(inputs)
    , out_min_(out_min)
    , out_max_(out_max)
    , conjunction_(conjunction)
    , implication_(implication) {
  if (inputs == 0 || inputs > kMaxInputs) {
    throw std::invalid_argument("FuzzyEngine: 1 to 4 inputs");
  }
  if (!(out_max > out_min)) {
    throw std::invalid_argument("FuzzyEngine: empty output range");
  }
}

int FuzzyEngine::add_input_term(std::size_t input, const Membership& m) {
  if (input >= inputs_) {
    throw std::invalid_argument("FuzzyEngine: no such input");
  }
  Variable& v = input_[input];
  if (v.count >= kMaxTerms) {
    throw std::length_error("FuzzyEngine: too many terms");
  }
  v.terms[v.count] = m;
  return static_cast<int>(v.count++);
}

int FuzzyEngine::add_output_term(const Membership& m) {
  if (output_.count >= kMaxTerms) {
    throw std::length_error("FuzzyEngine: too many output terms");
  }
  output_.terms[output_.count] = m;
  return static_cast<int>(output_.count++);
}

void FuzzyEngine::add_rule(const FuzzyRule& rule) {
  if (rule_count_ >= kMaxRules) {
    throw std::length_error("FuzzyEngine: too many rules");
  }
  for (std::size_t i = 0; i < kMaxInputs; ++i) {
    const int t = rule.terms[i];
    const bool used = i < inputs_;
    if (t != FuzzyRule::kAny &&
        (!used || t < 0 || static_cast<std::size_t>(t) >= input_[i].count)) {
      throw std::invalid_argument("FuzzyEngine: rule names an unknown input term");
    }
  }
  if (rule.output_term < 0 || static_cast<std::size_t>(rule.output_term) >= output_.count) {
    throw std::invalid_argument("FuzzyEngine: rule names an unknown output term");
  }
  rules_[rule_count_++] = rule;
}

double FuzzyEngine::input_membership(std::size_t input, int term, double x) const {
  return input_[input].terms[static_cast<std::size_t>(term)](x);
}

const std::array<double, FuzzyEngine::kMaxRules>&
FuzzyEngine::fire(const std::array<double, kMaxInputs>& x) {
  for (std::size_t r = 0; r < rule_count_; ++r) {
    const FuzzyRule& rule = rules_[r];
    double s = 1.0;
    for (std::size_t i = 0; i < inputs_; ++i) {
      if (rule.terms[i] == FuzzyRule::kAny) {
        continue;
      }
      const double mu = input_membership(i, rule.terms[i], x[i]);
      s = conjunction_ == Conjunction::Min ? std::min(s, mu) : s * mu;
    }
    strength_[r] = s * rule.weight;
  }
  return strength_;
}

double FuzzyEngine::evaluate(const std::array<double, kMaxInputs>& x) {
  fire(x);
  // Aggregate (max) the implied output sets and take the centroid on a fixed grid.
  double num = 0.0;
  double den = 0.0;
  const double step = (out_max_ - out_min_) / static_cast<double>(kResolution - 1);
  for (std::size_t k = 0; k < kResolution; ++k) {
    const double y = out_min_ + step * static_cast<double>(k);
    double mu = 0.0;
    for (std::size_t r = 0; r < rule_count_; ++r) {
      const double set = output_.terms[static_cast<std::size_t>(rules_[r].output_term)](y);
      const double implied =
          implication_ == Implication::Clip ? std::min(strength_[r], set) : strength_[r] * set;
      mu = std::max(mu, implied);
    }
    num += mu * y;
    den += mu;
  }
  return den > 0.0 ? num / den : 0.5 * (out_min_ + out_max_);
}

} // namespace fastrack::fusion
