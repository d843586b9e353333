#include "valvetrain_hil/analysis/streaming_order_tracking.h"

#include <cmath>
#include <stdexcept>
#include <string>

namespace valvetrain_hil::analysis {

AngleResampler::AngleResampler(int points_per_cycle, std::function<void(long long, double)> emit)
    : step_(2.0 * M_PI / points_per_cycle), emit_(std::move(emit)) {
  if (points_per_cycle < 8) throw std::invalid_argument("resample: fewer than 8 points per cycle");
}

void AngleResampler::push(double theta, double x) {
  if (count_ > 0 && !(theta > t_[3]))
    throw std::invalid_argument("resample: the cam angle does not increase (" + std::to_string(theta) + " after " +
                                std::to_string(t_[3]) + ")");
  for (int i = 0; i < 3; ++i) {
    t_[i] = t_[i + 1];
    x_[i] = x_[i + 1];
  }
  t_[3] = theta;
  x_[3] = x;
  if (++count_ < 4) {
    if (count_ == 2) next_grid_ = static_cast<long long>(std::ceil(theta / step_));  // from the second sample
    return;
  }
  // Grid points in [t1, t2): Hermite with finite-difference slopes (Catmull-Rom, non-uniform).
  const double t0 = t_[0], t1 = t_[1], t2 = t_[2], t3 = t_[3];
  const double h = t2 - t1;
  const double m1 = (x_[2] - x_[0]) / (t2 - t0) * h;
  const double m2 = (x_[3] - x_[1]) / (t3 - t1) * h;
  for (double a = static_cast<double>(next_grid_) * step_; a < t2; a = static_cast<double>(++next_grid_) * step_) {
    const double u = (a - t1) / h, u2 = u * u, u3 = u2 * u;
    emit_(next_grid_, (2 * u3 - 3 * u2 + 1) * x_[1] + (u3 - 2 * u2 + u) * m1 + (-2 * u3 + 3 * u2) * x_[2] + (u3 - u2) * m2);
  }
}

SynchronousAccumulator::SynchronousAccumulator(int N)
    : N_(N) {
  if (N <= 0) throw std::invalid_argument("synchronous average: no angle grid");
  const auto n = static_cast<std::size_t>(N);
  cycle_.assign(n, 0.0);
  sum_.assign(n, 0.0);
  sum_sq_.assign(n, 0.0);
  order_power_sum_.assign(n / 2 + 1, 0.0);
  fft_ = std::make_shared<RealFft>(n);
}

void SynchronousAccumulator::push(long long index, double value) {
  const long long c = static_cast<long long>(std::floor(static_cast<double>(index) / N_));
  const int k = static_cast<int>(index - c * N_);
  // A cycle counts when all its N points arrive consecutively from its first: after a break,
  // or entered part-way, it is skipped (filled_ < 0) until the next one begins.
  if (!has_prev_ || index != prev_ + 1 || k == 0) filled_ = k == 0 ? 0 : -1;
  has_prev_ = true;
  prev_ = index;
  if (filled_ < 0) return;
  cycle_[static_cast<std::size_t>(k)] = value;
  if (++filled_ < N_) return;
  for (int i = 0; i < N_; ++i) {
    const double v = cycle_[static_cast<std::size_t>(i)];
    sum_[static_cast<std::size_t>(i)] += v;
    sum_sq_[static_cast<std::size_t>(i)] += v * v;
  }
  const auto& X = fft_->forward(cycle_);
  for (std::size_t k = 0; k < X.size(); ++k) order_power_sum_[k] += std::norm(X[k]);
  if (cycles_ == 0) first_cycle_ = c;
  ++cycles_;
  filled_ = -1;
}

void SynchronousAccumulator::end_run() { has_prev_ = false; }

SynchronousAverage SynchronousAccumulator::result() const {
  if (cycles_ == 0) throw std::invalid_argument("synchronous average: the signal holds no whole cam cycle");
  SynchronousAverage out;
  out.cycles = cycles_;
  out.first_cycle = first_cycle_;
  out.mean.resize(static_cast<std::size_t>(N_));
  out.std_dev.resize(static_cast<std::size_t>(N_));
  double var_sum = 0.0, mean_sq = 0.0;
  for (int k = 0; k < N_; ++k) {
    const auto i = static_cast<std::size_t>(k);
    const double m = sum_[i] / cycles_;
    const double v = cycles_ > 1 ? std::max(0.0, (sum_sq_[i] - cycles_ * m * m) / (cycles_ - 1)) : 0.0;
    out.mean[i] = m;
    out.std_dev[i] = std::sqrt(v);
    var_sum += v;
    mean_sq += m * m;
  }
  out.scatter = mean_sq > 0.0 ? std::sqrt(var_sum / mean_sq) : 0.0;
  out.order_power.resize(order_power_sum_.size());
  for (std::size_t k = 0; k < order_power_sum_.size(); ++k) out.order_power[k] = order_power_sum_[k] / cycles_;
  return out;
}

}  // namespace valvetrain_hil::analysis
