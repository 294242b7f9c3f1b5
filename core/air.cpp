// Sound in air. The speed of sound is the ideal-gas law for dry air,
// c = 331.3 sqrt(1 + T / 273.15) m/s (T in degrees Celsius; 331.3 m/s at
// 0 degrees C). The absorption is ISO 9613-1:1993, section 6: the pure-tone
// attenuation coefficient alpha (Eq. 5) from the classical and rotational
// losses plus the vibrational relaxation of oxygen and nitrogen, whose
// relaxation frequencies (Eqs. 3, 4) depend on the molar concentration of
// water vapour, found from relative humidity through the saturation vapour
// pressure formula of annex B (Eq. B.1).
#include "core/air.h"

#include <cmath>

#include "core/check.h"

namespace rassl {
namespace {

constexpr double kReferencePressureKpa = 101.325;  // p_r, one standard atmosphere
constexpr double kReferenceTemperatureK = 293.15;  // T_0, 20 degrees C
constexpr double kTriplePointK = 273.16;           // T_01, triple point of water
constexpr double kCelsiusToKelvin = 273.15;

void CheckConditions(const AirConditions& air) {
  RASSL_CHECK_MSG(std::isfinite(air.temperature_c) && air.temperature_c > -kCelsiusToKelvin,
                  "temperature_c = " << air.temperature_c);
  RASSL_CHECK_MSG(std::isfinite(air.relative_humidity) && air.relative_humidity >= 0.0 &&
                      air.relative_humidity <= 100.0,
                  "relative_humidity = " << air.relative_humidity);
  RASSL_CHECK_MSG(std::isfinite(air.pressure_kpa) && air.pressure_kpa > 0.0,
                  "pressure_kpa = " << air.pressure_kpa);
}

}  // namespace

double SpeedOfSound(const AirConditions& air) {
  CheckConditions(air);
  return 331.3 * std::sqrt(1.0 + air.temperature_c / kCelsiusToKelvin);
}

double AirAttenuation(double frequency, const AirConditions& air) {
  CheckConditions(air);
  RASSL_CHECK_MSG(std::isfinite(frequency) && frequency > 0.0, "frequency = " << frequency);
  const double t = air.temperature_c + kCelsiusToKelvin;
  const double t_rel = t / kReferenceTemperatureK;
  const double p_rel = air.pressure_kpa / kReferencePressureKpa;

  // Molar concentration of water vapour h in percent (annex B): relative
  // humidity times saturation vapour pressure over ambient pressure.
  const double c = -6.8346 * std::pow(kTriplePointK / t, 1.261) + 4.6151;
  const double h = air.relative_humidity * std::pow(10.0, c) / p_rel;

  // Relaxation frequencies of oxygen and nitrogen in Hz (Eqs. 3 and 4).
  const double fr_o = p_rel * (24.0 + 4.04e4 * h * (0.02 + h) / (0.391 + h));
  const double fr_n = p_rel / std::sqrt(t_rel) *
                      (9.0 + 280.0 * h * std::exp(-4.170 * (std::cbrt(1.0 / t_rel) - 1.0)));

  // Pure-tone attenuation coefficient alpha in dB/m (Eq. 5).
  const double f2 = frequency * frequency;
  const double classical = 1.84e-11 / p_rel * std::sqrt(t_rel);
  const double oxygen = 0.01275 * std::exp(-2239.1 / t) / (fr_o + f2 / fr_o);
  const double nitrogen = 0.1068 * std::exp(-3352.0 / t) / (fr_n + f2 / fr_n);
  const double alpha_db = 8.686 * f2 * (classical + std::pow(t_rel, -2.5) * (oxygen + nitrogen));

  // A level drop of alpha dB is an energy factor 10^(-alpha/10) = exp(-m).
  return alpha_db / (10.0 * std::log10(std::exp(1.0)));
}

}  // namespace rassl
