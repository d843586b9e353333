#include "valvetrain_hil/output/csv_sink.h"

#include <cerrno>
#include <cstring>
#include <stdexcept>

namespace valvetrain_hil::output {

const std::vector<std::string>& csv_element_columns() {
  static const std::vector<std::string> columns = {
      "lift_kin_m",          "tappet_disp_m",       "normal_force_N",
      "friction_force_N",    "cam_torque_Nm",       "film_thickness_m",
      "entraining_velocity_m_s", "contact_offset_m", "pushrod_force_N",
      "spring_force_N",      "seat_force_N",        "valve_disp_m",
      "valve_vel_m_s",       "valve_accel_mps2",    "deflection_normal_m",
      "deflection_tangential_m", "angular_deviation_rad", "bending_slope_rad"};
  return columns;
}

namespace {
void put_values(std::FILE* f, const model::ElementSample& e) {
  const double v[] = {e.lift_kin_m,          e.tappet_disp_m,       e.normal_force_N,
                      e.friction_force_N,    e.cam_torque_Nm,       e.film_thickness_m,
                      e.entraining_velocity_m_s, e.contact_offset_m, e.pushrod_force_N,
                      e.spring_force_N,      e.seat_force_N,        e.valve_disp_m,
                      e.valve_vel_m_s,       e.valve_accel_mps2,    e.deflection_normal_m,
                      e.deflection_tangential_m, e.angular_deviation_rad, e.bending_slope_rad};
  static_assert(sizeof v / sizeof v[0] == 18, "one value per column");
  for (const double x : v) std::fprintf(f, ",%.9g", x);
}
}  // namespace

CsvSink::CsvSink(const std::string& path, int decimation)
    : file_(path), decimation_(decimation < 1 ? 1 : decimation) {}

CsvSink::~CsvSink() {
  if (out_) std::fclose(out_);
}

void CsvSink::begin(const model::OutputLayout& layout, const Provenance& p) {
  out_ = std::fopen(file_.temporary_path().c_str(), "w");
  if (!out_)
    throw std::runtime_error("cannot create " + file_.temporary_path() + ": " +
                             std::strerror(errno));
  std::fprintf(out_, "# valvetrain_hil %s (git %s)\n", p.package_version.c_str(),
               p.git_revision.c_str());
  std::fprintf(out_, "# config_file: %s\n# config_sha256: %s\n# engine: %s\n",
               p.config_file.c_str(), p.config_sha256.c_str(), p.engine_name.c_str());
  std::fprintf(out_, "# model: %s\n# model_description: %s\n", p.model.c_str(),
               p.model_description.c_str());
  std::fprintf(out_, "# integrator: %s\n# relative_tolerance: %g\n# absolute_tolerance: %g\n",
               p.integrator.c_str(), p.relative_tolerance, p.absolute_tolerance);
  std::fprintf(out_, "# sample_rate_hz: %.9g\n# decimation: %d\n", p.sample_rate_hz,
               decimation_);
  std::string nm;
  for (const auto& f : p.fields_not_modelled) nm += (nm.empty() ? "" : " ") + f;
  std::fprintf(out_, "# fields_not_modelled (NaN): %s\n", nm.empty() ? "none" : nm.c_str());
  for (const auto& n : p.notes) std::fprintf(out_, "# note: %s\n", n.c_str());
  std::fprintf(out_, "time_s,cam_angle_rad,cam_speed_rad_s,drive_torque_Nm");
  for (const auto& name : layout.element_names)
    for (const auto& col : csv_element_columns()) std::fprintf(out_, ",%s.%s", name.c_str(), col.c_str());
  std::fputc('\n', out_);
}

void CsvSink::write(const model::Sample& s) {
  if (count_++ % decimation_ != 0) return;
  std::fprintf(out_, "%.9g,%.9g,%.9g,%.9g", s.time_s, s.cam_angle_rad, s.cam_speed_rad_s,
               s.drive_torque_Nm);
  for (const auto& e : s.elements) put_values(out_, e);
  std::fputc('\n', out_);
}

void CsvSink::finish() {
  if (!out_) throw std::runtime_error("CSV output was never started");
  const bool write_ok = std::ferror(out_) == 0;
  const bool close_ok = std::fclose(out_) == 0;
  out_ = nullptr;
  if (!write_ok || !close_ok)
    throw std::runtime_error("error writing " + file_.temporary_path() + " (disk full?)");
  file_.commit();
}

}  // namespace valvetrain_hil::output
