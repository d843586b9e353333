#include "valvetrain_hil/analysis/real_fft.h"

#include <fftw3.h>

#include <cstring>
#include <mutex>
#include <stdexcept>

namespace valvetrain_hil::analysis {

namespace {
std::mutex& planner_mutex() {  // FFTW's planner is not thread-safe; execution is
  static std::mutex m;
  return m;
}
}  // namespace

RealFft::RealFft(std::size_t n) : n_(n), spectrum_(n / 2 + 1), signal_(n) {
  if (n < 2) throw std::invalid_argument("FFT length must be at least 2");
  in_ = fftw_alloc_real(n);
  out_ = fftw_alloc_complex(n / 2 + 1);
  std::lock_guard<std::mutex> lock(planner_mutex());
  forward_plan_ = fftw_plan_dft_r2c_1d(static_cast<int>(n), in_, static_cast<fftw_complex*>(out_), FFTW_ESTIMATE);
  inverse_plan_ = fftw_plan_dft_c2r_1d(static_cast<int>(n), static_cast<fftw_complex*>(out_), in_, FFTW_ESTIMATE);
}

RealFft::~RealFft() {
  std::lock_guard<std::mutex> lock(planner_mutex());
  fftw_destroy_plan(static_cast<fftw_plan>(forward_plan_));
  fftw_destroy_plan(static_cast<fftw_plan>(inverse_plan_));
  fftw_free(in_);
  fftw_free(out_);
}

const std::vector<std::complex<double>>& RealFft::forward(const std::vector<double>& x) {
  if (x.size() != n_) throw std::invalid_argument("FFT input of the wrong length");
  std::memcpy(in_, x.data(), n_ * sizeof(double));
  fftw_execute(static_cast<fftw_plan>(forward_plan_));
  const auto* out = static_cast<const fftw_complex*>(out_);
  for (std::size_t k = 0; k < spectrum_.size(); ++k) spectrum_[k] = {out[k][0], out[k][1]};
  return spectrum_;
}

const std::vector<double>& RealFft::inverse(const std::vector<std::complex<double>>& X) {
  if (X.size() != n_ / 2 + 1) throw std::invalid_argument("inverse FFT input of the wrong length");
  auto* out = static_cast<fftw_complex*>(out_);
  for (std::size_t k = 0; k < X.size(); ++k) {
    out[k][0] = X[k].real();
    out[k][1] = X[k].imag();
  }
  fftw_execute(static_cast<fftw_plan>(inverse_plan_));  // c2r overwrites its input: refilled each call
  for (std::size_t i = 0; i < n_; ++i) signal_[i] = in_[i] / static_cast<double>(n_);
  return signal_;
}

}  // namespace valvetrain_hil::analysis
