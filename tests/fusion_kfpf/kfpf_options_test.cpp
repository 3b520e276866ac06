// The KF-PF's thesis options, kept beside the defaults (issue 10: tested or removed):
// the APE likelihood (6-10, 6-15) and the best particle as the output.
#include "kfpf_fixture.hpp"

#include <fastrack/core/units.hpp>
#include <fastrack/fusion/quaternion.hpp>
#include <fastrack/fusion/trackers/kfpf/tracker_kfpf.hpp>

#include <gtest/gtest.h>

namespace fastrack::fusion {
namespace {

TEST(KfPfOptions, TheThesisApeLikelihoodTracksAKnownStart) {
  const test::SyntheticMotion m;
  const auto samples = test::make_samples(m, 20.0, 21);
  KfPfParams params = kfpf_params_for(20);
  params.likelihood = KfPfLikelihood::Ape;
  params.refiner.enabled = false; // the thesis' filter: the cloud alone
  KfPf tracker(test::station_for(m), params, 3);
  tracker.reset(test::known_start(m));
  test::feed(tracker, samples, 20.0);
  ASSERT_TRUE(tracker.state().valid);
  EXPECT_LT(to_eigen(tracker.state().orientation).angularDistance(m.orientation(20.0)) * kDegPerRad,
            3.0);
}

TEST(KfPfOptions, TheBestParticleOutputIsThatParticle) {
  const test::SyntheticMotion m;
  const auto samples = test::make_samples(m, 12.0, 22);
  KfPfParams params = kfpf_params_for(20);
  params.output = KfPfOutput::BestParticle;
  params.refiner.enabled = false; // else the refiner's orientation is the output
  KfPf tracker(test::station_for(m), params, 4);
  tracker.reset(test::known_start(m));
  test::feed(tracker, samples, 12.0);
  const Eigen::Quaterniond best = tracker.particle(tracker.filter_state().best);
  EXPECT_EQ(to_eigen(tracker.state().orientation).coeffs(), best.coeffs());
  EXPECT_LT(best.angularDistance(m.orientation(12.0)) * kDegPerRad, 3.0);
  // The weighted mean differs from it (the cloud has a spread).
  params.output = KfPfOutput::WeightedMean;
  KfPf mean(test::station_for(m), params, 4);
  mean.reset(test::known_start(m));
  test::feed(mean, samples, 12.0);
  EXPECT_NE(to_eigen(mean.state().orientation).coeffs(),
            mean.particle(mean.filter_state().best).coeffs());
}

} // namespace
} // namespace fastrack::fusion
