// FFTW wrapper (see core/fft.h). FFTW's planner is not thread-safe, so plan
// creation and destruction hold one mutex; execution with the new-array
// functions (fftw_execute_dft_r2c/c2r) is thread-safe. FFTW's c2r transform
// destroys its input, so Inverse works on a private copy.
#include "core/fft.h"

#include <fftw3.h>

#include <algorithm>
#include <mutex>
#include <vector>

#include "core/check.h"

namespace rassl {
namespace {

std::mutex& PlannerMutex() {
  static std::mutex mutex;
  return mutex;
}

// FFTW's arrays, aligned as the plans assume (fftw_malloc).
struct FftwDeleter {
  void operator()(void* p) const { fftw_free(p); }
};
template <typename T>
using FftwArray = std::unique_ptr<T[], FftwDeleter>;

template <typename T>
FftwArray<T> AllocateFftw(size_t count) {
  T* p = static_cast<T*>(fftw_malloc(sizeof(T) * count));
  RASSL_CHECK_MSG(p != nullptr, "fftw_malloc of " << count << " values failed");
  return FftwArray<T>(p);
}

}  // namespace

struct RealFft::Plans {
  fftw_plan forward = nullptr;
  fftw_plan inverse = nullptr;

  ~Plans() {
    std::lock_guard<std::mutex> lock(PlannerMutex());
    if (forward) fftw_destroy_plan(forward);
    if (inverse) fftw_destroy_plan(inverse);
  }
};

RealFft::RealFft(int size) : size_(size), plans_(std::make_unique<Plans>()) {
  RASSL_CHECK_MSG(size >= 2 && size % 2 == 0, "FFT size " << size << " must be even and >= 2");
  // Plan on scratch arrays; the new-array execute functions reuse the plan
  // on the caller's data, which must then be aligned alike (see Forward).
  auto time = AllocateFftw<double>(size);
  auto spectrum = AllocateFftw<fftw_complex>(bins());
  std::lock_guard<std::mutex> lock(PlannerMutex());
  plans_->forward =
      fftw_plan_dft_r2c_1d(size, time.get(), spectrum.get(), FFTW_ESTIMATE | FFTW_UNALIGNED);
  plans_->inverse = fftw_plan_dft_c2r_1d(size, spectrum.get(), time.get(),
                                         FFTW_ESTIMATE | FFTW_UNALIGNED | FFTW_DESTROY_INPUT);
  RASSL_CHECK(plans_->forward != nullptr && plans_->inverse != nullptr);
}

RealFft::~RealFft() = default;
RealFft::RealFft(RealFft&&) noexcept = default;
RealFft& RealFft::operator=(RealFft&&) noexcept = default;

void RealFft::Forward(std::span<const double> time,
                      std::span<std::complex<double>> spectrum) const {
  RASSL_CHECK_MSG(
      static_cast<int>(time.size()) == size_ && static_cast<int>(spectrum.size()) == bins(),
      "sizes " << time.size() << ", " << spectrum.size() << " for an FFT of " << size_);
  // FFTW_UNALIGNED plans accept any alignment; r2c leaves its input intact,
  // but its signature is non-const.
  fftw_execute_dft_r2c(plans_->forward, const_cast<double*>(time.data()),
                       reinterpret_cast<fftw_complex*>(spectrum.data()));
}

void RealFft::Inverse(std::span<const std::complex<double>> spectrum,
                      std::span<double> time) const {
  RASSL_CHECK_MSG(
      static_cast<int>(time.size()) == size_ && static_cast<int>(spectrum.size()) == bins(),
      "sizes " << spectrum.size() << ", " << time.size() << " for an FFT of " << size_);
  thread_local std::vector<std::complex<double>> scratch;
  scratch.assign(spectrum.begin(), spectrum.end());
  fftw_execute_dft_c2r(plans_->inverse, reinterpret_cast<fftw_complex*>(scratch.data()),
                       time.data());
  const double scale = 1.0 / size_;
  for (double& x : time) x *= scale;
}

int NextPowerOfTwo(int n) {
  RASSL_CHECK_MSG(n >= 1 && n <= (1 << 30), "n = " << n);
  int p = 1;
  while (p < n) p <<= 1;
  return p;
}

}  // namespace rassl
