#include "valvetrain_hil/model/kinematic_engine.h"

#include "valvetrain_hil/model/ehl_line_contact.h"
#include "valvetrain_hil/model/lubricant.h"
#include "valvetrain_hil/model/phasing.h"
#include "valvetrain_hil/model/rigid_valve_train.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <stdexcept>

namespace valvetrain_hil::model {

KinematicEngine::KinematicEngine(const EngineParameters& e, const std::vector<std::string>& active) {
  std::map<std::string, std::size_t> profile_index;
  profiles_.reserve(e.profiles.size());
  for (const auto& [name, table] : e.profiles) {
    profile_index[name] = profiles_.size();
    profiles_.emplace_back(table);
  }
  for (const auto& name : active) {
    const auto it = std::find_if(e.cams.begin(), e.cams.end(),
                                 [&](const CamParameters& c) { return c.name == name; });
    if (it == e.cams.end()) throw std::invalid_argument("no cam named '" + name + "'");
    const auto i = static_cast<std::size_t>(it - e.cams.begin());
    elements_.push_back({*it, e.valve_trains.at(i), &profiles_.at(profile_index.at(it->profile))});
    layout_.element_names.push_back(name);
  }
  layout_.model_name = "kinematic";
  layout_.model_description =
      "kinematic: rigid camshaft at constant speed, rigid valve trains (no vibration, no "
      "separation dynamics), Dowson-Higginson film on the rigid-train load, no friction";
  layout_.fields_not_modelled = {"friction_force_N"};
  const auto& s = e.surfaces;
  reduced_modulus_Pa_ = reduced_modulus(s.cam_youngs_modulus_Pa, s.cam_poisson_ratio,
                                        s.tappet_youngs_modulus_Pa, s.tappet_poisson_ratio);
  viscosity_Pa_s_ = viscosity_at(e.lubricant, e.lubricant.temperature_K);
  pressure_viscosity_1_Pa_ = e.lubricant.pressure_viscosity_1_Pa;
}

void KinematicEngine::sample(double t, double theta0, double omega, Sample& out) const {
  out.time_s = t;
  out.cam_angle_rad = wrap_angle(theta0 + omega * t);
  out.cam_speed_rad_s = omega;
  out.elements.resize(elements_.size());
  out.node_deflection_y_m.clear();
  out.node_deflection_z_m.clear();
  out.node_angular_deviation_rad.clear();
  double torque = 0.0;
  for (std::size_t k = 0; k < elements_.size(); ++k) {
    const Element& el = elements_[k];
    const CamLift lift = el.profile->at(out.cam_angle_rad - el.cam.lobe_centre_cam_angle_rad);
    const RigidTrainState rt = rigid_train(el.train, lift, omega);
    const FlatTappetKinematics kin = flat_tappet_kinematics(lift, el.cam.base_circle_radius_m, omega);
    ElementSample& o = out.elements[k];
    o.lift_kin_m = lift.lift_m;
    o.tappet_disp_m = rt.tappet_lift_m;
    o.normal_force_N = std::max(0.0, rt.required_normal_force_N);
    o.friction_force_N = NAN;
    o.cam_torque_Nm = o.normal_force_N * kin.contact_offset_m;
    o.entraining_velocity_m_s = kin.entraining_velocity_m_s;
    o.contact_offset_m = kin.contact_offset_m;
    o.film_thickness_m =
        o.normal_force_N > kFilmReportLoadFloor_N
            ? dowson_higginson_min_film({o.normal_force_N, kin.entraining_velocity_m_s,
                                         kin.radius_of_curvature_m, el.cam.width_m,
                                         reduced_modulus_Pa_, viscosity_Pa_s_,
                                         pressure_viscosity_1_Pa_})
            : NAN;
    o.pushrod_force_N = rt.pushrod_force_N;
    o.spring_force_N = rt.spring_force_N;
    o.seat_force_N = rt.seat_force_N;
    o.valve_disp_m = rt.valve_lift_m;
    o.valve_vel_m_s = rt.valve_velocity_m_s;
    o.valve_accel_mps2 = rt.valve_accel_m_s2;
    o.deflection_normal_m = 0.0;
    o.deflection_tangential_m = 0.0;
    o.angular_deviation_rad = 0.0;
    o.bending_slope_rad = 0.0;
    torque += o.cam_torque_Nm;
  }
  out.drive_torque_Nm = torque;
}

}  // namespace valvetrain_hil::model
