// Real-to-complex FFTs of one size (FFTW behind a pimpl; core/fft.cpp is the
// one file that includes fftw3.h). A plan is made once, with FFTW_ESTIMATE so
// the same input gives the same bits on every run, and executed on the
// caller's arrays; Forward and Inverse are const and thread-safe.
#pragma once

#include <complex>
#include <memory>
#include <span>

namespace rassl {

class RealFft {
 public:
  // size: the transform length, even and >= 2.
  explicit RealFft(int size);
  ~RealFft();
  RealFft(RealFft&&) noexcept;
  RealFft& operator=(RealFft&&) noexcept;

  int size() const { return size_; }
  int bins() const { return size_ / 2 + 1; }  // non-negative frequencies, DC .. Nyquist

  // X[k] = sum_n x[n] exp(-2 pi i k n / size), k = 0 .. size/2.
  // `time` has size() values, `spectrum` bins() values.
  void Forward(std::span<const double> time, std::span<std::complex<double>> spectrum) const;

  // The inverse of Forward, normalised (Inverse(Forward(x)) == x); the
  // imaginary parts of the DC and Nyquist bins are ignored.
  void Inverse(std::span<const std::complex<double>> spectrum, std::span<double> time) const;

 private:
  struct Plans;
  int size_ = 0;
  std::unique_ptr<Plans> plans_;
};

// The smallest power of two >= n (n >= 1).
int NextPowerOfTwo(int n);

}  // namespace rassl
