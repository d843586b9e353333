#include "candump_sink.h"

#include <cmath>
#include <stdexcept>

namespace valvetrain_hil::cli {

CandumpSink::CandumpSink(const std::string& path, std::string interface, runtime::CanProfile profile)
    : file_(path), interface_(std::move(interface)), profile_(profile) {}

CandumpSink::~CandumpSink() {
  if (out_) std::fclose(out_);
}

void CandumpSink::begin(const model::OutputLayout& layout, const output::Provenance& p) {
  out_ = std::fopen(file_.temporary_path().c_str(), "w");
  if (!out_) throw std::runtime_error("cannot create " + file_.temporary_path());
  encoder_ = std::make_unique<runtime::CanFrameEncoder>(layout, profile_.kind);
  origin_ = p.model_time_origin_s;
  sample_rate_ = p.sample_rate_hz;
  cadence_ = runtime::can_cadence(profile_, sample_rate_);
  decimators_.assign(layout.element_names.size(), runtime::Decimator::anti_alias(cadence_.accel_decimation));
}

void write_candump_comment(std::FILE* out, const std::string& text) { std::fprintf(out, "# %s\n", text.c_str()); }

void write_candump_line(std::FILE* out, double stamp_s, const std::string& interface, const can::CanFrame& f) {
  std::fprintf(out, "(%.6f) %s %03X%s", stamp_s, interface.c_str(), f.id, f.fd ? "##0" : "#");
  for (int i = 0; i < f.length; ++i) std::fprintf(out, "%02X", f.data[static_cast<std::size_t>(i)]);
  std::fputc('\n', out);
}

void CandumpSink::line(double t, const can::CanFrame& f) { write_candump_line(out_, origin_ + t, interface_, f); }

void CandumpSink::write(const model::Sample& s) {
  const auto due = [&](int every) { return index_ % static_cast<unsigned long long>(every) == 0; };
  if (due(cadence_.cam_state)) {
    line(s.time_s, encoder_->cam_state(s));
    if (profile_.kind == runtime::CanBusKind::Classic) line(s.time_s, encoder_->cam_time());
  }
  if (due(cadence_.contact))
    for (std::size_t k = 0; k < s.elements.size(); ++k) line(s.time_s, encoder_->contact(s, k));
  if (due(cadence_.status)) line(s.time_s, encoder_->status(runtime::CanStatus()));
  for (std::size_t k = 0; k < s.elements.size(); ++k) {
    double a = 0.0;
    if (!decimators_[k].push(s.elements[k].valve_accel_mps2, a)) continue;
    const std::uint64_t index = index_ / static_cast<unsigned long long>(cadence_.accel_decimation);
    can::CanFrame f;
    if (encoder_->accelerometer(k, index, a, f)) line(s.time_s, f);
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
