// Front-to-back symmetry of a train whose first and last cars are identical (T-M-T).
//
// Why T1 and T3 may differ: the train is mirror-symmetric about its middle, but its motion is not. Running
// forward, T1 leads: the track reaches its wheelsets first (the relative delays between a car's own wheels and
// its neighbour's have opposite signs for T1 and T3), and the creep laws' terms odd in V (the yaw angle's share
// of the lateral creepage, the rolling-radius difference's share of the longitudinal one) have the rolling
// direction built in. So forward, the leading and trailing cars ride differently, above all laterally.
// What must be equal: reflecting the train about its middle maps "T1 leading, running forward" onto "T3
// leading, running backward". So T1's indices running forward equal T3's running backward (and M2's bogie-1
// end equals its bogie-2 end), to round-off in the frequency domain and to the integrator's tolerance in the
// time domain; and both directions have the same eigenvalues. The mapping exercises the whole assembly: every
// element's position, the wheelset delays and the creep signs.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <cmath>
#include <string>
#include <vector>

#include "pneushield/vehicle/eigen_analysis.hpp"
#include "pneushield/vehicle/frequency_response.hpp"
#include "pneushield/vehicle/ride_index.hpp"
#include "pneushield/vehicle/time_domain.hpp"
#include "pneushield/vehicle/track.hpp"
#include "pneushield/vehicle/train.hpp"

namespace pneushield::vehicle {
namespace {

constexpr double kSpeed = 300.0 / 3.6;
constexpr double kPi = 3.14159265358979323846;

// Channel name in the mirror image: T1 <-> T3, bogie1 <-> bogie2 (ax, pitch and yaw change sign, which a
// PSD or an RMS does not see).
std::string Mirrored(const std::string& name) {
  std::string out = name;
  auto swap = [&out](const std::string& a, const std::string& b) {
    const std::string marker = "\x01";
    for (std::size_t pos; (pos = out.find(a)) != std::string::npos;) out.replace(pos, a.size(), marker);
    for (std::size_t pos; (pos = out.find(b)) != std::string::npos;) out.replace(pos, b.size(), a);
    for (std::size_t pos; (pos = out.find(marker)) != std::string::npos;) out.replace(pos, 1, b);
  };
  swap("T1.", "T3.");
  swap("bogie1", "bogie2");
  return out;
}

std::vector<std::string> FloorChannels() {
  std::vector<std::string> names;
  for (const char* car : {"T1", "M2", "T3"}) {
    for (const char* q : {".floor_centre.ax", ".floor_centre.ay", ".floor_centre.az", ".carbody.roll",
                          ".carbody.pitch", ".carbody.yaw", ".floor_bogie1.ay", ".floor_bogie1.az", ".floor_bogie2.ay",
                          ".floor_bogie2.az"})
      names.push_back(std::string(car) + q);
  }
  return names;
}

TrainParams WindshieldTrain(TravelDirection travel) {
  TrainParams p;
  p.intercar.element = IntercarElement::kWindshield;
  p.intercar.windshield.subunit_count = 5;
  p.contact.conicity = 0.1;
  p.travel = travel;
  return p;
}

ResponseSpectra Spectra(const TrainParams& params) {
  const LinearTrainModel model = BuildTrain(params, kSpeed);
  const TrackSpectrum spectrum = TrackSpectrum::German(true);
  const InputPsd psd = [&](TrackComponent c, double f) { return spectrum.Temporal(c, f, kSpeed); };
  return ComputeResponseSpectra(model, FloorChannels(), FrequencyGrid(0.1, 40.0, 0.01), psd);
}

RideDirection DirectionOf(const std::string& name) {
  if (name.find(".az") != std::string::npos) return RideDirection::kVertical;
  return RideDirection::kLateral;
}

TEST(FrontBackSymmetry, T1RunningForwardRidesAsT3RunningBackward) {
  // Round-off of two modal solves of a ~110-state system whose matrices differ only in signs and order of
  // summation: 1e-8 of each channel's largest PSD value.
  constexpr double kRoundOff = 1e-8;
  const ResponseSpectra forward = Spectra(WindshieldTrain(TravelDirection::kForward));
  const ResponseSpectra backward = Spectra(WindshieldTrain(TravelDirection::kBackward));
  for (const std::string& name : FloorChannels()) {
    const int a = forward.OutputIndex(name), b = backward.OutputIndex(Mirrored(name));
    ASSERT_GE(a, 0) << name;
    ASSERT_GE(b, 0) << Mirrored(name);
    const double scale = forward.psd.col(a).cwiseAbs().maxCoeff();
    ASSERT_GT(scale, 0.0) << name;
    EXPECT_LT((forward.psd.col(a) - backward.psd.col(b)).cwiseAbs().maxCoeff(), kRoundOff * scale)
        << name << " forward vs " << Mirrored(name) << " backward";
    EXPECT_NEAR(forward.rms[static_cast<std::size_t>(a)], backward.rms[static_cast<std::size_t>(b)],
                kRoundOff * forward.rms[static_cast<std::size_t>(a)])
        << name;
  }
}

TEST(FrontBackSymmetry, LeadingAndTrailingCarsDifferWhileRunningForward) {
  // The direction of travel is physics, not round-off: forward, T1 (leading) and T3 (trailing) are not equal.
  // A model that ignored the delays' sign or the creep direction would make them equal. The spectra differ by
  // far more than the round-off bound of the previous test (bound: 1e4 times it), although the indices
  // barely do (the lateral floor Sperling of the end cars differs by well under 1 %: the difference sits in
  // narrow bands where the wheelbase filtering of the two cars' neighbours differs).
  constexpr double kMinSpectralDifference = 1e-4;
  const ResponseSpectra forward = Spectra(WindshieldTrain(TravelDirection::kForward));
  const ResponseSpectra backward = Spectra(WindshieldTrain(TravelDirection::kBackward));
  // (Not the centre's vertical: a symmetric car's bounce is decoupled from its pitch, and with the default
  // gangway, which has no vertical stiffness, only pitch couples neighbouring cars vertically; so a car-centre
  // az sees its own wheelsets alone, in the same pattern for T1 and T3.)
  for (const char* name : {"T1.floor_centre.ay", "T1.floor_bogie1.ay", "T1.floor_bogie1.az"}) {
    const int a = forward.OutputIndex(name), b = forward.OutputIndex(Mirrored(name));
    const double scale = forward.psd.col(a).cwiseAbs().maxCoeff();
    const double diff = (forward.psd.col(a) - forward.psd.col(b)).cwiseAbs().maxCoeff();
    EXPECT_GT(diff, kMinSpectralDifference * scale) << name << " vs " << Mirrored(name);
    std::printf("%s vs %s running forward: largest PSD difference %.3g of the peak\n", name, Mirrored(name).c_str(),
                diff / scale);
  }
  const auto sperling = [](const ResponseSpectra& s, const std::string& name) {
    const int i = s.OutputIndex(name);
    const Eigen::VectorXd col = s.psd.col(i);
    return SperlingFromPsd(s.frequency_Hz, std::vector<double>(col.data(), col.data() + col.size()),
                           DirectionOf(name));
  };
  const double t1 = sperling(forward, "T1.floor_centre.ay"), t3 = sperling(forward, "T3.floor_centre.ay");
  std::printf("lateral floor Sperling forward: T1 %.4f T3 %.4f\n", t1, t3);
  EXPECT_NEAR(sperling(backward, "T3.floor_centre.ay"), t1, 1e-9 * t1);
  EXPECT_NEAR(sperling(backward, "T1.floor_centre.ay"), t3, 1e-9 * t3);
}

TEST(FrontBackSymmetry, BothDirectionsHaveTheSameEigenvalues) {
  // The backward train is the forward one reflected, so the spectra of eigenvalues coincide (1e-7 of |s|:
  // round-off of two eigendecompositions).
  constexpr double kRoundOff = 1e-7;
  const ModalAnalysis f = ComputeModes(BuildTrain(WindshieldTrain(TravelDirection::kForward), kSpeed), false);
  const ModalAnalysis b = ComputeModes(BuildTrain(WindshieldTrain(TravelDirection::kBackward), kSpeed), false);
  ASSERT_TRUE(f.ok() && b.ok());
  ASSERT_EQ(f.modes.size(), b.modes.size());
  for (const Mode& m : f.modes) {
    double nearest = 1e300;
    for (const Mode& o : b.modes) nearest = std::min(nearest, std::abs(m.eigenvalue - o.eigenvalue));
    EXPECT_LT(nearest, kRoundOff * std::max(1.0, std::abs(m.eigenvalue))) << m.eigenvalue;
  }
}

TEST(FrontBackSymmetry, TimeDomainWithThePneumaticWindshieldMapsOntoTheBackwardRun) {
  // Nonlinear windshield and bilinear yaw dampers on a synthesised track (all components): T1's floor
  // accelerations running forward equal T3's running backward within the integrator's tolerance (rtol 1e-7
  // here: 1e-4 of the channel's peak over 3 s).
  constexpr double kIntegratorTolerance = 1e-4;
  TrainParams params = WindshieldTrain(TravelDirection::kForward);
  params.secondary.yaw_damper.law = DamperLaw::kBilinear;
  const LinearTrainModel forward = BuildTrain(params, kSpeed);
  params.travel = TravelDirection::kBackward;
  const LinearTrainModel backward = BuildTrain(params, kSpeed);
  const TrackProfile profile(TrackSpectrum::German(true),
                             {TrackComponent::kAlignment, TrackComponent::kVertical, TrackComponent::kCrossLevel},
                             kSpeed * 4 + 80, 2 * kPi * 0.1 / kSpeed, 2 * kPi * 40 / kSpeed, 7);
  TimeDomainOptions options;
  options.duration_s = 3.0;
  options.warmup_s = 0.5;
  options.rtol = 1e-7;
  const auto rf = SimulateTimeDomain(forward, ProfileInputs(forward, profile), options);
  const auto rb = SimulateTimeDomain(backward, ProfileInputs(backward, profile), options);
  ASSERT_TRUE(rf.ok) << rf.message;
  ASSERT_TRUE(rb.ok) << rb.message;
  for (const char* name : {"T1.floor_centre.ay", "T1.floor_centre.az", "T1.floor_bogie1.ay", "M2.floor_bogie1.ay",
                           "M2.floor_centre.ay"}) {
    const auto& a = rf.channels[static_cast<std::size_t>(forward.OutputIndex(name))];
    const auto& b = rb.channels[static_cast<std::size_t>(backward.OutputIndex(Mirrored(name)))];
    ASSERT_EQ(a.size(), b.size());
    double peak = 0.0, diff = 0.0;
    for (std::size_t i = 0; i < a.size(); ++i) {
      peak = std::max(peak, std::abs(a[i]));
      diff = std::max(diff, std::abs(a[i] - b[i]));
    }
    EXPECT_GT(peak, 0.0) << name;
    EXPECT_LT(diff, kIntegratorTolerance * peak) << name << " forward vs " << Mirrored(name) << " backward";
  }
}

}  // namespace
}  // namespace pneushield::vehicle
