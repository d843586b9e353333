// Parameter structs of one engine's camshaft and valve train, in SI units.
//
// The physics layer consumes these; the configuration layer (src/config) fills them from
// YAML and validates them. Nothing here knows where the numbers came from.
#pragma once

#include <map>
#include <string>
#include <vector>

namespace valvetrain_hil::model {

/// Isotropic linear-elastic material of the camshaft.
struct Material {
  double youngs_modulus_Pa = 0.0;
  double shear_modulus_Pa = 0.0;
  double density_kg_m3 = 0.0;
};

/// One axial segment of constant (possibly hollow) circular section, measured from the
/// input (drive) end.
struct ShaftSegment {
  double from_m = 0.0;
  double to_m = 0.0;
  double outer_diameter_m = 0.0;
  double inner_diameter_m = 0.0;  ///< 0 for a solid section
};

/// A journal bearing as radial spring-dampers in the shaft's two cross-section planes.
/// Plane y is the reference direction of the tappet axis angle; z is 90 deg from it in the
/// direction of rotation.
struct Journal {
  std::string name;
  double position_m = 0.0;  ///< centre of the bearing along the axis
  double width_m = 0.0;
  double stiffness_y_N_m = 0.0;
  double stiffness_z_N_m = 0.0;
  double damping_y_Ns_m = 0.0;
  double damping_z_Ns_m = 0.0;
};

enum class DriveType {
  PrescribedSpeed,  ///< the input-end node follows the commanded speed exactly
  Compliant,        ///< the command drives the input end through a torsional spring-damper
};

struct DriveEnd {
  DriveType type = DriveType::PrescribedSpeed;
  double stiffness_Nm_rad = 0.0;  ///< Compliant only
  double damping_Nms_rad = 0.0;   ///< Compliant only
  double inertia_kg_m2 = 0.0;     ///< Compliant only: gear or pulley on the input end
};

struct CamshaftParameters {
  Material material;
  std::vector<ShaftSegment> segments;  ///< contiguous, from 0 to the shaft length
  double max_element_length_m = 0.0;   ///< FE mesh refinement bound
  double rayleigh_mass_1_s = 0.0;      ///< C = alpha M + beta K, alpha in 1/s
  double rayleigh_stiffness_s = 0.0;   ///< beta in s
  std::vector<Journal> journals;
  DriveEnd drive;

  double length_m() const { return segments.empty() ? 0.0 : segments.back().to_m; }
};

/// Tabulated tappet lift over one cam revolution. angle_rad is the cam angle relative to
/// the lobe centre (the phasing puts the lobe centre on the engine's cam angle).
struct LiftTable {
  std::vector<double> angle_rad;  ///< strictly increasing, last = first + 2 pi
  std::vector<double> lift_m;     ///< tappet lift above the base circle, last = first
  double smoothing_lambda_rad4 = 0.0;  ///< periodic smoothing spline weight (see cam_profile.h)
};

enum class ValveKind { Inlet, Exhaust };

struct CamParameters {
  std::string name;  ///< display name, "In.1" .. "Ex.4"
  int cylinder = 0;
  ValveKind kind = ValveKind::Inlet;
  double position_m = 0.0;  ///< centre of the lobe along the shaft axis from the input end
  double width_m = 0.0;     ///< lobe width = EHL line-contact length
  double base_circle_radius_m = 0.0;
  double tappet_axis_angle_rad = 0.0;  ///< direction of the tappet axis in the y-z section
  std::string profile;                 ///< key into EngineParameters::profiles
  /// Cam angle (input end) at which this lobe's centre passes the tappet axis; derived from
  /// the firing order and the lobe-centre angles, never configured per cam.
  double lobe_centre_cam_angle_rad = 0.0;
};

/// Firing order and lobe-centre angles: the single source of per-cam phases.
struct Phasing {
  std::vector<int> firing_order;       ///< e.g. 1, 3, 4, 2
  double inlet_lobe_centre_rad = 0.0;  ///< cam angle after the cylinder's firing TDC
  double exhaust_lobe_centre_rad = 0.0;
};

struct TappetParameters {
  double mass_kg = 0.0;
};

/// Pushrod as a 2-DOF subsystem: its mass split between its two ends, joined by the
/// axial stiffness EA/L.
struct PushrodParameters {
  double mass_kg = 0.0;
  double stiffness_N_m = 0.0;
  double damping_ratio = 0.0;
};

/// Rocker arm as a 2-DOF subsystem: rotation about its pivot, and translation of the pivot
/// on the compliant pedestal (shaft and bracket) along the line of the valve.
struct RockerParameters {
  double inertia_kg_m2 = 0.0;          ///< about the pivot
  double ratio = 0.0;                  ///< valve-side arm / pushrod-side arm
  double pushrod_arm_m = 0.0;          ///< pivot to pushrod cup
  double mass_kg = 0.0;                ///< mass carried by the pedestal spring
  double pedestal_stiffness_N_m = 0.0;
  double damping_ratio = 0.0;
  /// Force of the rocker's return spring at the pushrod cup: holds rocker, pushrod and tappet
  /// together while the lash is open (0: they float).
  double return_preload_N = 0.0;
};

/// Valve as a 2-DOF subsystem: the upper mass (tip, keepers, retainer) and the lower mass
/// (stem and head) joined by the stem stiffness. The spring's own mass is not in here.
struct ValveParameters {
  double upper_mass_kg = 0.0;
  double lower_mass_kg = 0.0;
  double stem_stiffness_N_m = 0.0;
  double damping_ratio = 0.0;
};

/// Valve spring as a distributed-parameter body (wave equation), fixed on the head,
/// moving with the retainer. Only the active coils take part in the wave; the inactive end
/// coils sit on the head (fixed) and under the retainer (moving with the valve), half each.
struct SpringParameters {
  double rate_N_m = 0.0;
  double mass_kg = 0.0;      ///< whole spring
  double active_coils = 0.0;
  double total_coils = 0.0;  ///< >= active_coils
  double preload_N = 0.0;    ///< at the installed length (valve closed)

  double active_mass_kg() const { return mass_kg * active_coils / total_coils; }
  /// Mass of the inactive coils under the retainer, moving with the valve.
  double retainer_dead_mass_kg() const { return 0.5 * (mass_kg - active_mass_kg()); }
  int elements = 0;        ///< discretisation of the wave equation
  double damping_ratio = 0.0;
};

/// Contact stiffnesses along the chain, each with its damping ratio. All are unilateral:
/// stiffness and damping drop to zero on separation.
struct ContactParameters {
  double cam_tappet_stiffness_N_m = 0.0;
  double tappet_pushrod_stiffness_N_m = 0.0;
  double pushrod_rocker_stiffness_N_m = 0.0;
  double rocker_valve_stiffness_N_m = 0.0;  ///< the lash sits in this contact
  double valve_seat_stiffness_N_m = 0.0;
  double damping_ratio = 0.0;
};

struct ValveTrainParameters {
  TappetParameters tappet;
  PushrodParameters pushrod;
  RockerParameters rocker;
  ValveParameters valve;
  SpringParameters spring;
  ContactParameters contacts;
  double lash_m = 0.0;  ///< cold clearance at the valve tip
};

enum class ViscosityTemperatureLaw {
  Reynolds,  ///< eta = eta_ref exp(-beta (T - T_ref))
  Vogel,     ///< eta = eta_ref exp(B / (T - C) - B / (T_ref - C))
};

struct LubricantParameters {
  double viscosity_Pa_s = 0.0;  ///< at the reference temperature, ambient pressure
  double reference_temperature_K = 0.0;
  ViscosityTemperatureLaw law = ViscosityTemperatureLaw::Reynolds;
  double reynolds_beta_1_K = 0.0;  ///< Reynolds law
  double vogel_b_K = 0.0;          ///< Vogel law
  double vogel_c_K = 0.0;          ///< Vogel law
  double pressure_viscosity_1_Pa = 0.0;  ///< Barus alpha
  double temperature_K = 0.0;            ///< oil temperature in the contact
  double limiting_shear_stress_Pa = 0.0;  ///< caps the viscous shear stress
};

struct SurfaceParameters {
  double cam_youngs_modulus_Pa = 0.0;
  double cam_poisson_ratio = 0.0;
  double tappet_youngs_modulus_Pa = 0.0;
  double tappet_poisson_ratio = 0.0;
  double composite_roughness_m = 0.0;  ///< sigma = sqrt(sigma_cam^2 + sigma_tappet^2)
  double boundary_friction_coefficient = 0.0;
  /// Greenwood-Tripp roughness parameter (asperity density x tip radius x sigma).
  double asperity_eta_beta_sigma = 0.0;
  /// sigma / beta of the asperity model (sigma over asperity tip radius).
  double asperity_sigma_over_beta = 0.0;
};

struct EngineParameters {
  std::string name;
  double rated_cam_speed_rad_s = 0.0;
  Phasing phasing;
  CamshaftParameters camshaft;
  std::map<std::string, LiftTable> profiles;
  std::vector<CamParameters> cams;
  /// Valve-train parameters per cam (same order as cams), defaults merged with overrides.
  std::vector<ValveTrainParameters> valve_trains;
  LubricantParameters lubricant;
  SurfaceParameters surfaces;
  /// Names of the cams whose valve trains are driven (the others are not on the shaft).
  std::vector<std::string> active_elements;
};

}  // namespace valvetrain_hil::model
