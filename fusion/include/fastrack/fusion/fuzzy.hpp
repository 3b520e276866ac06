// A small fuzzy-inference engine (Mamdani): triangular and trapezoidal
// membership functions, min/product conjunction, max aggregation, centroid
// defuzzification. Fixed-capacity arrays: building the engine allocates
// nothing and evaluating it never does (used per sample by the detectors).
#pragma once

#include <array>
#include <cstddef>

namespace fastrack::fusion {

/// Trapezoid a ≤ b ≤ c ≤ d: 0 below a, rising to 1 at b, 1 to c, falling to 0 at d.
/// A triangle has b == c; a left shoulder has a == b (1 at and below a), a right
/// shoulder c == d (1 at and above d).
struct Membership {
  double a = 0.0;
  double b = 0.0;
  double c = 0.0;
  double d = 0.0;

  static Membership triangle(double lo, double peak, double hi) { return {lo, peak, peak, hi}; }
  static Membership trapezoid(double a, double b, double c, double d) { return {a, b, c, d}; }
  /// 1 up to `full`, falling to 0 at `zero`.
  static Membership left_shoulder(double full, double zero) { return {full, full, full, zero}; }
  /// 0 up to `zero`, rising to 1 at `full` and beyond.
  static Membership right_shoulder(double zero, double full) { return {zero, full, full, full}; }

  bool left_open() const { return a == b; }
  bool right_open() const { return c == d; }
  double operator()(double x) const;
};

enum class Conjunction { Min, Product }; ///< AND: min (Mamdani) or product
enum class Implication { Clip, Scale };  ///< rule strength clips (min) or scales the output set

struct FuzzyRule {
  static constexpr int kAny = -1; ///< this input does not matter for the rule
  static constexpr std::size_t kMaxInputs = 4;
  std::array<int, kMaxInputs> terms{kAny, kAny, kAny, kAny}; ///< one term index per input
  int output_term = 0;
  double weight = 1.0;
};

class FuzzyEngine {
public:
  static constexpr std::size_t kMaxInputs = FuzzyRule::kMaxInputs;
  static constexpr std::size_t kMaxTerms = 8;
  static constexpr std::size_t kMaxRules = 32;
  static constexpr std::size_t kResolution = 201; ///< points of the centroid integral

  /// `inputs` input variables; the output is defined on [out_min, out_max].
  FuzzyEngine(std::size_t inputs, double out_min, double out_max,
              Conjunction conjunction = Conjunction::Min,
              Implication implication = Implication::Clip);

  /// Adds a term to input `input` (returns its index). Throws std::length_error when full.
  int add_input_term(std::size_t input, const Membership& m);
  int add_output_term(const Membership& m);
  /// Throws std::invalid_argument on an unknown term, std::length_error when full.
  void add_rule(const FuzzyRule& rule);

  /// Membership of `x` in term `term` of input `input`.
  double input_membership(std::size_t input, int term, double x) const;
  /// Firing strength of each rule for the inputs (only the first rule_count() are set).
  const std::array<double, kMaxRules>& fire(const std::array<double, kMaxInputs>& x);
  /// Centroid of the aggregated output set; the midpoint of the output range if no rule fires.
  double evaluate(const std::array<double, kMaxInputs>& x);
  std::size_t rule_count() const { return rule_count_; }
  double last_rule_strength(std::size_t rule) const { return strength_[rule]; }

private:
  struct Variable {
    std::array<Membership, kMaxTerms> terms{};
    std::size_t count = 0;
  };
  std::size_t inputs_;
  double out_min_;
  double out_max_;
  Conjunction conjunction_;
  Implication implication_;
  std::array<Variable, kMaxInputs> input_{};
  Variable output_{};
  std::array<FuzzyRule, kMaxRules> rules_{};
  std::size_t rule_count_ = 0;
  std::array<double, kMaxRules> strength_{};
};

} // namespace fastrack::fusion
