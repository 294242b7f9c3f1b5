// Sound in air: the speed of sound and the ISO 9613-1 atmospheric absorption.
// Both halves use it (physics, not geometry): the simulator to attenuate paths
// and the inverse tracer to amplify rays (paper Eq. 2).
#pragma once

namespace rassl {

struct AirConditions {
  double temperature_c = 20.0;      // degrees Celsius
  double relative_humidity = 50.0;  // percent, 0..100
  double pressure_kpa = 101.325;    // kPa
};

// Speed of sound in m/s for dry air at the given temperature.
double SpeedOfSound(const AirConditions& air);

// The energy (intensity) attenuation coefficient m(f) in 1/m, so that energy
// decays as exp(-m L) over a path of length L. ISO 9613-1 gives the pressure
// attenuation alpha in dB/m; m = alpha / (10 log10 e).
double AirAttenuation(double frequency, const AirConditions& air);

}  // namespace rassl
