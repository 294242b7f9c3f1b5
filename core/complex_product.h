// Complex products without the C99 Annex G recovery of infinities that
// std::complex's operator* carries (a call to __muldc3 whenever the plain
// product comes out NaN): every spectrum here is finite, and that branch
// kept the direction finder's per-bin loops from vectorising. The same
// operations in the same order as the plain product, so finite inputs give
// the same bits.
#pragma once

#include <complex>

namespace rassl {

// a b.
inline std::complex<double> Product(std::complex<double> a, std::complex<double> b) {
  return {a.real() * b.real() - a.imag() * b.imag(), a.real() * b.imag() + a.imag() * b.real()};
}

// conj(a) b.
inline std::complex<double> ConjugateProduct(std::complex<double> a, std::complex<double> b) {
  return Product(std::conj(a), b);
}

}  // namespace rassl
