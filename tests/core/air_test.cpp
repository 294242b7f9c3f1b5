// Air: the speed of sound and ISO 9613-1 atmospheric absorption against the
// standard's Table 1.
#include "core/air.h"

#include <gtest/gtest.h>

#include <cmath>

namespace rassl {
namespace {

// ISO 9613-1:1993 Table 1, pure-tone attenuation coefficient alpha in dB/km
// at 101.325 kPa. Values as transcribed from the standard in two public test
// suites (the ITA-Toolbox ISO 9613-1 check script, RWTH Aachen, and a
// pytest suite "against ISO 9613-1:1993 Table 1"), which agree where they
// overlap. The table is computed at the exact midband frequencies
// 1000 * 10^(k/10) Hz (note 5 of section 6.4), so the test uses those.
struct TableEntry {
  double temperature_c;
  double relative_humidity;
  int band_k;  // frequency 1000 * 10^(k/10) Hz
  double alpha_db_per_km;
};

const TableEntry kTable1[] = {
    {20, 10, -13, 0.270},  {20, 100, -13, 0.0403},                       // 50 Hz
    {20, 80, -13, 0.0501},                                               // 50 Hz
    {20, 50, -10, 0.294},  {20, 100, -10, 0.158},                        // 100 Hz
    {20, 10, -9, 0.776},   {20, 50, -9, 0.445},    {20, 70, -9, 0.339},  // 125 Hz
    {20, 10, 0, 14.1},     {20, 70, 0, 4.98},      {20, 80, 0, 5.15},    // 1 kHz
    {20, 100, 0, 5.42},                                                  // 1 kHz
    {20, 10, 6, 109.0},    {20, 100, 6, 19.4},                           // 4 kHz
    {20, 15, 8, 175.0},                                                  // 6.3 kHz
    {20, 80, 10, 105.0},                                                 // 10 kHz
    {-20, 50, 0, 9.14},    {0, 50, 0, 6.83},       {0, 15, 0, 18.3},     // 1 kHz
    {10, 70, 6, 32.8},     {30, 50, 0, 7.03},      {30, 70, 6, 23.1},    //
    {50, 10, 9, 155.0},    {50, 70, -10, 0.0913},                        //
};

// One transcribed entry is left out: 20 C, 50 %, 50 Hz is given there as
// 7.94e-2 dB/km where Eq. 5 gives 7.84e-2, most likely a misread digit
// (the neighbouring entries agree to 0.1 %); not checked against the paper
// standard itself.
//
// The table gives 3 significant figures: rounding alone moves a value by up
// to half a unit in the third digit, at most 0.5 % of it.
constexpr double kRelativeTolerance = 0.005;

TEST(Air, AttenuationMatchesIso9613Table1) {
  const double db_per_neper = 10.0 * std::log10(std::exp(1.0));
  for (const TableEntry& entry : kTable1) {
    AirConditions air;
    air.temperature_c = entry.temperature_c;
    air.relative_humidity = entry.relative_humidity;
    air.pressure_kpa = 101.325;
    const double frequency = 1000.0 * std::pow(10.0, entry.band_k / 10.0);
    // AirAttenuation is the energy coefficient m; alpha [dB/m] = 10 log10(e) m.
    const double alpha_db_per_km = AirAttenuation(frequency, air) * db_per_neper * 1000.0;
    EXPECT_NEAR(alpha_db_per_km, entry.alpha_db_per_km, kRelativeTolerance * entry.alpha_db_per_km)
        << "T " << entry.temperature_c << " C, RH " << entry.relative_humidity << " %, f "
        << frequency << " Hz";
  }
}

TEST(Air, AttenuationIsEnergyCoefficient) {
  // A level drop of alpha dB over L metres is the energy factor exp(-m L).
  AirConditions air;
  const double m = AirAttenuation(4000.0, air);
  const double level_drop_db = -10.0 * std::log10(std::exp(-m * 100.0));
  const double alpha_db_per_m = m * 10.0 * std::log10(std::exp(1.0));
  EXPECT_NEAR(level_drop_db, 100.0 * alpha_db_per_m, 1e-12);
  EXPECT_GT(m, 0.0);
}

TEST(Air, AttenuationGrowsWithFrequencyAndFallsWithPressure) {
  AirConditions air;
  double previous = 0.0;
  for (double f = 50.0; f <= 20000.0; f *= 1.25) {
    const double m = AirAttenuation(f, air);
    EXPECT_GT(m, previous) << "f " << f;
    previous = m;
  }
  // Thinner air at the same humidity: relaxation frequencies drop with
  // pressure and the classical term rises; at 1 kHz the total differs.
  AirConditions thin = air;
  thin.pressure_kpa = 80.0;
  EXPECT_NE(AirAttenuation(1000.0, thin), AirAttenuation(1000.0, air));
}

TEST(Air, SpeedOfSoundFollowsTheIdealGasLaw) {
  // c = 331.3 sqrt(1 + T / 273.15): 331.3 m/s at 0 C, 343.2 m/s at 20 C.
  AirConditions air;
  air.temperature_c = 0.0;
  EXPECT_DOUBLE_EQ(SpeedOfSound(air), 331.3);
  air.temperature_c = 20.0;
  EXPECT_NEAR(SpeedOfSound(air), 343.2, 0.05);  // the usual 20 C figure, 4 digits
  air.temperature_c = 30.0;
  EXPECT_NEAR(SpeedOfSound(air), 331.3 * std::sqrt(303.15 / 273.15), 1e-12);
}

}  // namespace
}  // namespace rassl
