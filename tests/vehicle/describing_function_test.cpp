// The windshield subunit's describing function in the train: its small-amplitude limit is the Zener
// linearisation, and the direct frequency-domain path that uses it equals the modal path when it is.
#include <gtest/gtest.h>

#include <cmath>

#include "pneushield/vehicle/describing_function.hpp"
#include "pneushield/vehicle/frequency_response.hpp"
#include "pneushield/vehicle/train.hpp"

namespace pneushield::vehicle {
namespace {

TEST(DescribingFunction, SmallStrokeTendsToTheZenerLinearization) {
  // At 1 um the pressure swing (~50 Pa) stays in the laminar band: README "Small-signal (Zener) result" says the periodic
  // steady state reproduces the Zener K* to ~1e-5; allow 1e-4 for the loop's sampling and tolerances.
  constexpr double kSmallSignal = 1e-4;
  const TrainParams p;
  const SubunitParams& sp = p.intercar.windshield.subunit;
  DescribingFunctionOptions o;
  o.amplitude_m = 1e-6;
  o.f_min_Hz = 0.5;
  o.f_max_Hz = 8.0;
  o.points_per_decade = 2;
  const DescribingFunction df = SubunitDescribingFunction(sp, p.intercar.windshield.ambient, o);
  ASSERT_TRUE(df.ok()) << df.message;
  ASSERT_GE(df.frequency_Hz.size(), 3u);
  const PortLinearization zener = SubunitLinearization(Subunit(sp, p.intercar.windshield.ambient));
  for (std::size_t i = 0; i < df.frequency_Hz.size(); ++i) {
    const std::complex<double> k = zener.DynamicStiffness(2 * M_PI * df.frequency_Hz[i]);
    EXPECT_LT(std::abs(df.stiffness[i] - k), kSmallSignal * std::abs(k)) << df.frequency_Hz[i];
    EXPECT_LT(std::abs(df(df.frequency_Hz[i]) - df.stiffness[i]), 1e-12 * std::abs(k));
  }
  // Held constant outside the grid.
  EXPECT_EQ(df(0.01), df.stiffness.front());
  EXPECT_EQ(df(100.0), df.stiffness.back());
}

TEST(DescribingFunction, FiniteStrokeMatchesTheIndependentReference) {
  // README "Finite-stroke reference", sizing example at X = 1 mm: K' = 0.5095 MN/m, C_eq = 80.52 kN s/m at 1 Hz and
  // 0.9452 MN/m, 35.83 kN s/m at 2 Hz (two scipy models agree to 3-4 digits): 0.3 %.
  constexpr double kReference = 3e-3;
  DescribingFunctionOptions o;
  o.amplitude_m = 1e-3;
  o.f_min_Hz = 1.0;
  o.f_max_Hz = 2.0;
  o.points_per_decade = 1;
  const DescribingFunction df = SubunitDescribingFunction(SubunitParams{}, Ambient{}, o);
  ASSERT_TRUE(df.ok()) << df.message;
  ASSERT_EQ(df.frequency_Hz.size(), 2u);
  EXPECT_NEAR(df.stiffness[0].real(), 0.5095e6, kReference * 0.5095e6);
  EXPECT_NEAR(df.stiffness[0].imag() / (2 * M_PI * 1.0), 80.52e3, kReference * 80.52e3);
  EXPECT_NEAR(df.stiffness[1].real(), 0.9452e6, kReference * 0.9452e6);
  EXPECT_NEAR(df.stiffness[1].imag() / (2 * M_PI * 2.0), 35.83e3, kReference * 35.83e3);
}

TEST(DescribingFunction, DirectPathWithPortStiffnessEqualsModalPath) {
  // With each subunit's dynamic_stiffness set to its own linearisation, the direct path (which uses it)
  // must equal the modal path (which uses the state-space realisation): 1e-7 as in the modal test.
  constexpr double kRoundOff = 1e-7;
  TrainParams p;
  p.intercar.element = IntercarElement::kWindshield;
  const LinearTrainModel linear = BuildTrain(p, 250 / 3.6);
  LinearTrainModel described = linear;
  int set = 0;
  for (Port& port : described.ports) {
    if (port.name.find("subunit") == std::string::npos) continue;
    const PortLinearization l = port.linear;
    port.dynamic_stiffness = [l](double f) { return l.DynamicStiffness(2 * M_PI * f); };
    ++set;
  }
  EXPECT_EQ(set, 24);
  const std::vector<std::string> outputs = {"M2.floor_centre.ax", "M2.carbody.yaw", "J12.subunit1.stroke"};
  const std::vector<double> grid = {0.3, 1.1, 4.0};
  auto psd = [](TrackComponent, double f) { return 1e-6 / (1 + f); };
  const ResponseSpectra a = ComputeResponseSpectra(linear, outputs, grid, psd);
  const ResponseSpectra b = ComputeResponseSpectra(described, outputs, grid, psd);
  EXPECT_EQ(a.method, ResponseMethod::kModal);
  EXPECT_EQ(b.method, ResponseMethod::kDirect);
  for (int o = 0; o < 3; ++o)
    for (int i = 0; i < 3; ++i) EXPECT_NEAR(b.psd(i, o), a.psd(i, o), kRoundOff * a.psd(i, o)) << outputs[o];
}

}  // namespace
}  // namespace pneushield::vehicle
