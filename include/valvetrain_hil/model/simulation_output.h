// What every model (kinematic, reference, real-time) produces at one sample time: the one
// interface the CSV, bag, topic, CAN and comparison consumers read.
#pragma once

#include <string>
#include <vector>

namespace valvetrain_hil::model {

/// One valve-train element and its cam at one instant. SI units; NaN where the model
/// producing it has no value (documented per model).
struct ElementSample {
  double lift_kin_m = 0.0;               ///< cam lift at the current angle (kinematic)
  double tappet_disp_m = 0.0;            ///< tappet displacement along its axis
  double normal_force_N = 0.0;           ///< cam-tappet normal force, >= 0
  double friction_force_N = 0.0;         ///< cam-tappet friction force on the cam
  double cam_torque_Nm = 0.0;            ///< T = F_n e + F_f (r_b + s), resisting rotation
  double film_thickness_m = 0.0;         ///< EHL film; NaN while the contact is unloaded
  double entraining_velocity_m_s = 0.0;  ///< u_m
  double contact_offset_m = 0.0;         ///< e = s'
  double pushrod_force_N = 0.0;          ///< compressive positive
  double spring_force_N = 0.0;           ///< valve spring on the retainer
  double seat_force_N = 0.0;             ///< valve seat on the valve
  double valve_disp_m = 0.0;             ///< valve lift off the seat
  double valve_vel_m_s = 0.0;
  double valve_accel_mps2 = 0.0;         ///< the virtual accelerometer's quantity
  double deflection_normal_m = 0.0;      ///< camshaft bending at this cam, along the tappet axis
  double deflection_tangential_m = 0.0;  ///< ... across it in the cross-section
  double angular_deviation_rad = 0.0;    ///< shaft angle at this cam minus the input angle
  /// Slope of the bending line at this cam along the tappet axis, d(deflection_normal)/dx: it
  /// tilts the line contact across the lobe's width (the lubrication margin of `sweep`).
  double bending_slope_rad = 0.0;
};

struct Sample {
  double time_s = 0.0;          ///< model time
  double cam_angle_rad = 0.0;   ///< input end, wrapped to [0, 2 pi)
  double cam_speed_rad_s = 0.0;
  double drive_torque_Nm = 0.0;  ///< torque the drive applies at the input end
  std::vector<ElementSample> elements;           ///< per active element, layout order
  std::vector<double> node_deflection_y_m;       ///< per shaft node
  std::vector<double> node_deflection_z_m;       ///< per shaft node
  std::vector<double> node_angular_deviation_rad;  ///< per shaft node
  /// Set by the caller: false when this sample's node vectors are not wanted (the node reads
  /// them at its state rate only). A model may then leave them as they were: the real-time
  /// model does, saving a third of its output's work.
  bool want_shaft_nodes = true;
  /// Set by the caller: false when this sample's element details are not wanted: the tappet's
  /// displacement, the pushrod's and spring's forces, the valve's displacement and velocity,
  /// and the shaft's deflections, angular deviation and slope at the cams (the node reads them
  /// at its state rate; a virtual sensor's element at every sample: element_details_always). A model may then
  /// leave them as they were: the real-time model does, two thirds of its output's work. The
  /// contact's fields (forces, torque, film), the valve's acceleration and the drive's are
  /// always filled.
  bool want_element_details = true;
  /// Set by the caller: per element (layout order), its details wanted at every sample, also
  /// where want_element_details is false (a virtual sensor reads one of them at that element);
  /// empty: none.
  std::vector<char> element_details_always;
};

/// Names and geometry that stay fixed for a run.
struct OutputLayout {
  std::string model_name;                  ///< "kinematic", "reference", "realtime"
  std::string model_description;           ///< one line people read in summaries
  std::vector<std::string> element_names;  ///< display names, "In.2"
  std::vector<double> node_positions_m;    ///< shaft nodes along the axis
  /// Which ElementSample fields this model does not compute (left NaN), by CSV suffix.
  std::vector<std::string> fields_not_modelled;
};

}  // namespace valvetrain_hil::model
