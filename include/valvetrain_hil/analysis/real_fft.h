// A forward real-to-complex FFT of one fixed length through FFTW (plan made once, reused):
// X_k = sum_n x_n exp(-2 pi i k n / N), k = 0 .. N/2. Not thread-safe (one plan, one buffer).
#pragma once

#include <complex>
#include <cstddef>
#include <vector>

namespace valvetrain_hil::analysis {

class RealFft {
 public:
  explicit RealFft(std::size_t n);
  ~RealFft();
  RealFft(const RealFft&) = delete;
  RealFft& operator=(const RealFft&) = delete;

  std::size_t size() const { return n_; }
  /// The N/2 + 1 coefficients of `x` (x.size() == size()).
  const std::vector<std::complex<double>>& forward(const std::vector<double>& x);
  /// The inverse of a one-sided spectrum, scaled by 1/N (so inverse(forward(x)) == x).
  const std::vector<double>& inverse(const std::vector<std::complex<double>>& X);

 private:
  std::size_t n_;
  double* in_;
  void* out_;  // fftw_complex*
  void* forward_plan_;
  void* inverse_plan_;
  std::vector<std::complex<double>> spectrum_;
  std::vector<double> signal_;
};

}  // namespace valvetrain_hil::analysis
