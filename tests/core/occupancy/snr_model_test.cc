#include "core/occupancy/snr_model.h"

#include <cmath>

#include <gtest/gtest.h>

namespace fleetmap::occupancy {
namespace {

double Integrate(double (*f)(double, double, double), double a, double b, double p1, double p2) {
  const int n = 200000;
  const double h = (b - a) / n;
  double s = 0.0;
  for (int i = 0; i < n; ++i) s += f(a + (i + 0.5) * h, p1, p2);
  return s * h;
}

TEST(SnrModelTest, DensitiesIntegrateToOne) {
  for (const double k : {0.0, 2.0, 10.0}) {
    for (const double omega_db : {20.0, 45.0}) {
      const double omega = std::pow(10.0, omega_db / 10.0);
      EXPECT_NEAR(Integrate(&LosDensity, -100.0, 100.0, omega, k), 1.0, 1e-6)
          << "K " << k << " Omega " << omega_db << " dB";
      EXPECT_NEAR(Integrate(&RiceDensity, 0.0, 20.0 * std::sqrt(omega), omega, k), 1.0, 1e-6);
    }
  }
  EXPECT_NEAR(Integrate(&NlosDensity, -100.0, 150.0, 27.0, 10.0), 1.0, 1e-9);
}

TEST(SnrModelTest, RiceWithoutALosComponentIsRayleigh) {
  const double omega = 4.0;
  for (const double r : {0.1, 1.0, 2.5}) {
    EXPECT_NEAR(RiceDensity(r, omega, 0.0), 2.0 * r / omega * std::exp(-r * r / omega), 1e-12);
  }
}

TEST(SnrModelTest, StrongReadingsAreLosWeakOnesNlosWithThePapersDefaults) {
  const SnrModelOptions defaults;
  EXPECT_EQ(defaults.k_rice, 2.0);
  EXPECT_EQ(defaults.nlos_offset_db, 18.0);
  EXPECT_EQ(defaults.nlos_sigma_db, 10.0);
  // Omega_hat_dB = 45 dB-Hz: the strongest reading of the satellite.
  const SnrLikelihood strong = EvaluateSnr(44.0, 45.0, defaults);
  const SnrLikelihood weak = EvaluateSnr(25.0, 45.0, defaults);
  EXPECT_GT(strong.los, 10.0 * strong.nlos);
  EXPECT_GT(weak.nlos, 10.0 * weak.los);
  // Large powers do not overflow the Bessel function.
  const SnrLikelihood huge = EvaluateSnr(90.0, 90.0, SnrModelOptions{30.0, 18.0, 10.0});
  EXPECT_TRUE(std::isfinite(huge.los) && huge.los > 0.0);
}

}  // namespace
}  // namespace fleetmap::occupancy
