#include "valvetrain_hil/ros/message_conversion.h"

#include "valvetrain_hil/model/names.h"
#include "valvetrain_hil/ros/topics.h"

namespace valvetrain_hil::ros_glue {

std::string topics::valve_acceleration(const std::string& graph_name) {
  return "valve_acceleration/" + graph_name;
}

ros::Time stamp_of(double origin, double t) {
  // Split to keep nanosecond resolution: origin (~1.7e9 s) + t would lose it in one double.
  ros::Time stamp;
  stamp.fromSec(origin);
  return stamp + ros::Duration(t);
}

void fill_cam_state(const model::Sample& s, const ros::Time& stamp, CamState& msg) {
  msg.header.stamp = stamp;
  msg.model_time = s.time_s;
  msg.angle = s.cam_angle_rad;
  msg.speed = s.cam_speed_rad_s;
  msg.drive_torque = s.drive_torque_Nm;
}

void fill_contacts(const model::Sample& s, const model::OutputLayout& layout,
                   const ros::Time& stamp, CamContactArray& msg) {
  msg.header.stamp = stamp;
  msg.model_time = s.time_s;
  msg.contacts.resize(s.elements.size());
  for (std::size_t k = 0; k < s.elements.size(); ++k) {
    const auto& e = s.elements[k];
    auto& c = msg.contacts[k];
    c.name = layout.element_names[k];
    c.normal_force = e.normal_force_N;
    c.friction_force = e.friction_force_N;
    c.cam_torque = e.cam_torque_Nm;
    c.film_thickness = e.film_thickness_m;
    c.entraining_velocity = e.entraining_velocity_m_s;
    c.contact_offset = e.contact_offset_m;
    c.lift_kinematic = e.lift_kin_m;
    c.tappet_displacement = e.tappet_disp_m;
  }
}

void fill_valve_train(const model::Sample& s, const model::OutputLayout& layout,
                      const ros::Time& stamp, ValveTrainMotionArray& msg) {
  msg.header.stamp = stamp;
  msg.model_time = s.time_s;
  msg.elements.resize(s.elements.size());
  for (std::size_t k = 0; k < s.elements.size(); ++k) {
    const auto& e = s.elements[k];
    auto& m = msg.elements[k];
    m.name = layout.element_names[k];
    m.valve_lift = e.valve_disp_m;
    m.valve_velocity = e.valve_vel_m_s;
    m.valve_acceleration = e.valve_accel_mps2;
    m.pushrod_force = e.pushrod_force_N;
    m.spring_force = e.spring_force_N;
    m.seat_force = e.seat_force_N;
  }
}

void fill_camshaft_state(const model::Sample& s, const model::OutputLayout& layout,
                         const ros::Time& stamp, CamshaftState& msg) {
  msg.header.stamp = stamp;
  msg.model_time = s.time_s;
  msg.node_position = layout.node_positions_m;
  msg.deflection_y = s.node_deflection_y_m;
  msg.deflection_z = s.node_deflection_z_m;
  msg.angular_deviation = s.node_angular_deviation_rad;
}

SimulationMetadata make_metadata(const output::Provenance& p, const ros::Time& stamp) {
  SimulationMetadata m;
  m.header.stamp = stamp;
  m.package_version = p.package_version;
  m.git_revision = p.git_revision;
  m.config_file = p.config_file;
  m.config_sha256 = p.config_sha256;
  m.engine_name = p.engine_name;
  m.model = p.model;
  m.model_description = p.model_description;
  m.integrator = p.integrator;
  m.relative_tolerance = p.relative_tolerance;
  m.absolute_tolerance = p.absolute_tolerance;
  m.sample_rate = p.sample_rate_hz;
  m.model_time_origin = p.model_time_origin_s;
  m.element_names = p.element_names;
  for (const auto& n : p.element_names) m.element_graph_names.push_back(model::to_graph_name(n));
  m.fields_not_modelled = p.fields_not_modelled;
  m.notes = p.notes;
  return m;
}

}  // namespace valvetrain_hil::ros_glue
