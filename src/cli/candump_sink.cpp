#include "candump_sink.h"

#include <cmath>
#include <stdexcept>

namespace valvetrain_hil::cli {

CandumpSink::CandumpSink(const std::string& path, std::string interface)
    : file_(path), interface_(std::move(interface)) {}

CandumpSink::~CandumpSink() {
  if (out_) std::fclose(out_);
}

void CandumpSink::begin(const model::OutputLayout& layout, const output::Provenance& p) {
  out_ = std::fopen(file_.temporary_path().c_str(), "w");
  if (!out_) throw std::runtime_error("cannot create " + file_.temporary_path());
  encoder_ = std::make_unique<runtime::CanFrameEncoder>(layout);
  origin_ = p.model_time_origin_s;
  sample_rate_ = p.sample_rate_hz;
  const auto every = [&](double rate_hz) {
    const double n = sample_rate_ / rate_hz;
    if (n < 1.0 || std::abs(n - std::round(n)) > 1e-9)
      throw std::invalid_argument("a CAN log needs a sample rate that is a multiple of " + std::to_string(rate_hz) + " Hz");
    return static_cast<int>(std::lround(n));
  };
  per_cam_state_ = every(1000.0);
  per_contact_ = every(200.0);
  per_status_ = every(10.0);
  per_accel_ = every(10000.0);
  decimators_.assign(layout.element_names.size(), runtime::Decimator(per_accel_));
}

void write_candump_line(std::FILE* out, double stamp_s, const std::string& interface, const can::CanFrame& f) {
  std::fprintf(out, "(%.6f) %s %03X%s", stamp_s, interface.c_str(), f.id, f.fd ? "##0" : "#");
  for (int i = 0; i < f.length; ++i) std::fprintf(out, "%02X", f.data[static_cast<std::size_t>(i)]);
  std::fputc('\n', out);
}

void CandumpSink::line(double t, const can::CanFrame& f) { write_candump_line(out_, origin_ + t, interface_, f); }

void CandumpSink::write(const model::Sample& s) {
  if (index_ % static_cast<unsigned long long>(per_cam_state_) == 0) line(s.time_s, encoder_->cam_state(s));
  if (index_ % static_cast<unsigned long long>(per_contact_) == 0)
    for (std::size_t k = 0; k < s.elements.size(); ++k) line(s.time_s, encoder_->contact(s, k));
  if (index_ % static_cast<unsigned long long>(per_status_) == 0) line(s.time_s, encoder_->status(runtime::CanStatus()));
  for (std::size_t k = 0; k < s.elements.size(); ++k) {
    double a = 0.0;
    if (!decimators_[k].push(s.elements[k].valve_accel_mps2, a)) continue;
    const std::uint64_t index10k = index_ / static_cast<unsigned long long>(per_accel_);
    can::CanFrame f;
    if (encoder_->accelerometer(k, index10k, a, f)) line(s.time_s, f);
  }
  ++index_;
}

void CandumpSink::finish() {
  if (!out_) throw std::runtime_error("CAN log was never started");
  const bool ok = std::fflush(out_) == 0 && std::fclose(out_) == 0;
  out_ = nullptr;
  if (!ok) throw std::runtime_error("cannot write " + file_.temporary_path());
  file_.commit();
}

}  // namespace valvetrain_hil::cli
