#include "valvetrain_hil/model/realtime_model.h"

#include "function_clones.h"
#include "modal_kernels.h"

#include "valvetrain_hil/model/cam_tappet_parameters.h"
#include "valvetrain_hil/model/camshaft_fe.h"
#include "valvetrain_hil/model/ehl_line_contact.h"
#include "valvetrain_hil/model/lubricant.h"
#include "valvetrain_hil/model/modal_reduction.h"
#include "valvetrain_hil/model/phasing.h"
#include "valvetrain_hil/model/seat_restitution.h"
#include "valvetrain_hil/model/valve_landing.h"

#include <Eigen/Eigenvalues>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <map>
#include <stdexcept>

namespace valvetrain_hil::model {

namespace {
/// One reduced part of the shaft (a bending plane or torsion): retained modes, their shapes
/// at the cams and at every node, and the dropped modes' static flexibility there.
struct ShaftPart {
  int offset = 0, modes = 0;          // first state index, retained modes
  Eigen::MatrixXd at_cams;            // cams x modes
  Eigen::MatrixXd at_nodes;           // nodes x modes (node 0 row zero when prescribed)
  Eigen::MatrixXd damping;            // modes x modes (symmetric)
  Eigen::MatrixXd damping_coupling;   // the same without its diagonal
  Eigen::VectorXd omega2;
  Eigen::MatrixXd residual;           // cams x cams [m/N] or [rad/(N m)]
  Eigen::MatrixXd residual_lagged;    // residual without its diagonal: the other cams' lagged share
  Eigen::MatrixXd residual_at_nodes;  // nodes x cams
  Eigen::VectorXd inertia_load;       // modal load per unit input acceleration (torsion)
  // Bending only: the slope dv/dx at the cams from [modal coordinates; cam loads] (the slope is
  // the DOF after the deflection at each node, camshaft_fe.h).
  Eigen::MatrixXd slopes_out;
  // Outputs from [modal coordinates; cam loads] in one product each: [at_nodes, +-residual_at_nodes]
  // and [at_cams, +-residual], in bending with the slopes' rows below (the sign of the load: +
  // forces in bending, - torques in torsion).
  Eigen::MatrixXd nodes_out, cams_out;
  void build_outputs(double load_sign) {
    nodes_out.resize(at_nodes.rows(), modes + residual_at_nodes.cols());
    nodes_out << at_nodes, load_sign * residual_at_nodes;
    cams_out.resize(at_cams.rows() + slopes_out.rows(), modes + residual.cols());
    if (slopes_out.rows() > 0)
      cams_out << at_cams, load_sign * residual, slopes_out;
    else
      cams_out << at_cams, load_sign * residual;
  }
  std::vector<double> hz;

  /// node_dof[i]: the reduced matrices' DOF of node i, -1 where held.
  void build(const Eigen::MatrixXd& m, const Eigen::MatrixXd& k, const Eigen::MatrixXd& c,
             double cutoff_hz, const std::vector<int>& cam_dofs, const std::vector<int>& node_dof,
             bool bending = false) {
    const ModalBasis b = modal_reduction(m, k, cutoff_hz, cam_dofs);
    modes = static_cast<int>(b.omega_rad_s.size());
    omega2 = b.omega_rad_s.cwiseAbs2();
    for (int i = 0; i < modes; ++i) hz.push_back(b.omega_rad_s[i] / (2 * M_PI));
    damping = b.shapes.transpose() * c * b.shapes;
    const int nc = static_cast<int>(cam_dofs.size()), nn = static_cast<int>(node_dof.size());
    at_cams.resize(nc, modes);
    for (int j = 0; j < nc; ++j) at_cams.row(j) = b.shapes.row(cam_dofs[static_cast<std::size_t>(j)]);
    residual = b.residual_flexibility;
    // Dropped-mode flexibility from every node to the cams (the columns of G_res at the cams).
    const Eigen::MatrixXd g_res = b.dropped_flexibility();
    Eigen::MatrixXd g(g_res.rows(), nc);
    for (int j = 0; j < nc; ++j) g.col(j) = g_res.col(cam_dofs[static_cast<std::size_t>(j)]);
    at_nodes = Eigen::MatrixXd::Zero(nn, modes);
    residual_at_nodes = Eigen::MatrixXd::Zero(nn, nc);
    for (int i = 0; i < nn; ++i) {
      const int d = node_dof[static_cast<std::size_t>(i)];
      if (d < 0) continue;
      at_nodes.row(i) = b.shapes.row(d);
      residual_at_nodes.row(i) = g.row(d);
    }
    if (bending) {
      slopes_out.resize(nc, modes + nc);
      for (int j = 0; j < nc; ++j) {
        const int d = cam_dofs[static_cast<std::size_t>(j)] + 1;
        slopes_out.row(j) << b.shapes.row(d), g.row(d);
      }
    }
    shapes = b.shapes;
  }
  Eigen::MatrixXd shapes;
};

/// y (+)= alpha A x with the vectorised kernel (Eigen's products of these small dynamic
/// matrices cost more in dispatch than in arithmetic).
void mv(const Eigen::MatrixXd& a, const double* x, double* y, double alpha = 1.0, bool accumulate = false) {
  kernels::matvec(static_cast<int>(a.rows()), static_cast<int>(a.cols()), a.data(), x, alpha, accumulate, y);
}

/// ReducedElement's contacts by index, for messages.
constexpr const char* kContact[ReducedElement::kContacts] = {"cam-tappet", "rocker-valve", "valve seat"};

void cutoff_check(int modes, const std::vector<double>& hz, double cutoff_hz, const char* what) {
  if (modes < 1) {
    char msg[200];
    std::snprintf(msg, sizeof msg, "cut-off %g Hz keeps no %s mode (the lowest is at %.0f Hz)", cutoff_hz, what,
                  hz.empty() ? 0.0 : *std::min_element(hz.begin(), hz.end()));
    throw std::invalid_argument(msg);
  }
}
}  // namespace

struct RealtimeModel::Shaft {
  ShaftPart y, z, torsion;
  int nodes = 0;
  Eigen::VectorXd torsion_mass;  // per node (drive inertia included when compliant)
  Eigen::RowVectorXd torsion_k_row0, torsion_c_row0;
  Eigen::RowVectorXd drive_torque_on_x, drive_torque_on_v, drive_torque_on_torque;  // prescribed drive
  Eigen::VectorXd output_in;  // [modal coordinates; cam loads] of one part, output()'s work space
  // Loads of the last evaluation at each cam, [fy; fz; torque] (the lagged coupling through the
  // residual, the outputs' dropped-mode share).
  Eigen::VectorXd loads;
  // The whole shaft's coupling in a few products over its coordinates (contiguous: y, z,
  // torsion) instead of each part's small ones (fourteen calls and four Eigen expressions per
  // evaluation were 12 % of a run's instructions, most of it in the calls; callgrind):
  //  - motion: [deflection along each cam's tappet axis; angular deviation at each cam], the
  //    retained modes' share from `motion_on_modes` (2 cams x coordinates), the other cams'
  //    last loads' from `motion_on_loads` (2 cams x 3 cams);
  //  - the coordinates' generalised forces from the loads by `modal_load` (coordinates x 3
  //    cams), the damping between them (block diagonal).
  Eigen::MatrixXd motion_on_modes, motion_on_loads, modal_load, damping_all, damping_coupling_all;
  Eigen::MatrixXd normal_on_modes;  // motion_on_modes' deflection rows (the input's acceleration)
  Eigen::VectorXd omega2_all, inertia_load_all;
  Eigen::VectorXd motion, motion_rate;  // work space
  Eigen::VectorXd motion_accel;  // the shaft's acceleration along each tappet axis (the previous step's)
  // output()'s work space (sized once: output allocates nothing once the sample is sized)
  Eigen::VectorXd cy, cz, cphi;  // bending: the cams' deflections, then their slopes
};

/// What a step changes in an element besides its coordinates and a step taken again needs
/// back (it starts from a copy: advance_to): the base in use, the film, the seat's impulse
/// since the last output, the last evaluation's contact forces (the next balance's start).
struct RealtimeModel::ElementMotion {
  const ReducedElement* model = nullptr;
  int base = 0;
  // The valve's velocity change at the base switches since the last output: the seat's
  // impact, which the projection makes instantaneous (output() reports it as an acceleration).
  double seat_impulse_m_s = 0.0;
  double film = 1e-6;
  std::size_t profile_hint = 0;  // the cam profile's last interval
  ReducedElement::Forces forces;
  // Valve deactivation: `engaged` follows `engage_request` on the base circle (set_engaged).
  bool engaged = true;
  // The valve's landing (RealtimeModel::enter_landing; its state in Element::landing_state):
  // since when, since when the seat has held the valve without letting go (NAN: open).
  bool landing = false;
  double landing_since_t = 0.0, seat_held_since_t = NAN;
  double landing_retry_t = 0.0;  // a landing that could not end tries again from then on
  // The cam input at the last evaluation (u, u', u'') and its time: where a landing's
  // sub-steps start.
  double input_t = 0.0, input[3] = {0.0, 0.0, 0.0};
  // The valve's velocity change over the second half of the last step, up to its end before
  // any switch there: the back half of the sample's centred window (output()). NaN where
  // nothing switched and the element did not land: the end's acceleration serves.
  double valve_back_half_m_s = NAN;
};

struct RealtimeModel::Element : ElementMotion {
  ValveLanding::Input landing_input() const { return {u, u_dot, u_ddot, u_ddot_shaft}; }
  ValveLanding::State landing_state;  // while landing (not in ElementMotion: StepStart copies it only then)
  ValveLanding::State landing_ahead;  // output()'s look half a step ahead (work space)
  // The last evaluation's input and lubrication, for the film update and the outputs (every
  // evaluation sets them anew before reading them, so a step taken again needs no copy of
  // them; only the quasi-static start reads lub.film_dh_m across evaluations, and it takes no
  // steps).
  CamTappetResult<double> lub{};
  CamLift lift;
  double u = 0, u_dot = 0, u_ddot = 0, w_local = 0, rho = 0;
  double u_ddot_shaft = 0;  // the shaft's share of u_ddot (ReducedElement::evaluate)
  double cam_lift_m = 0.0;  // the lobe's lift, engaged or not
  std::string name;
  int offset = 0, cam = 0;  // state offset, index among the shaft's cams
  double cos_a = 1.0, sin_a = 0.0;
  const CamProfile* profile = nullptr;
  double lobe_centre_rad = 0.0;
  CamTappetParameters contact;
  // Three bases (reduced_element.h): [kOpen] the valve off its seat, [kSeated] on it, [kFree]
  // on it with the tappet off its cam; `model` is the one in use, switched when the seat or
  // the tappet's cam contact closes or opens, the state projected across.
  enum Base { kOpen, kSeated, kFree, kBases };
  std::unique_ptr<ReducedElement> bases[kBases];
  ReducedElement::Projection projection[kBases][kBases];  // [from][to]
  double tappet_free_deceleration_m_s2 = 0.0;  // the return preload on the tappet side's mass
  int slots = 0;  // state coordinates reserved: the largest base's modes (the others' rest at zero)
  // The outputs that are linear in the state, built once per base, in this order.
  enum Probe { kTappetDisp, kValveDisp, kValveVel, kPushrodForce, kSpringForce, kProbes };
  ReducedElement::ProbeSet probes[kBases];
  double spring_preload_N = 0.0;
  // The valve's restitution on its seat (seat_restitution.h) and the deceleration its spring's
  // preload gives it off the seat (what ends a bounce).
  double seat_restitution = 0.0, seat_deceleration_m_s2 = 0.0;
  bool engage_request = true;
  double film_decay = 0.0, film_decay_step = -1.0;  // exp(-h / tau_track) for the step h
  // Each base's coordinates' flows over the step lengths of flows_ (same index): copied in at a
  // base switch (recomputing them, sines and exponentials, was 5 % of a run's instructions).
  std::vector<FlowCoefficients> base_flows[kBases][2];  // [base][flows_ index], slots each
  // The landing base (RealtimeModelOptions::landing_cutoff_hz; null: none), the projections
  // from the open base onto it and from it onto each base, its outputs' probes.
  std::unique_ptr<ValveLanding> lander;
  ReducedElement::Projection to_landing, from_landing[kBases];
  ReducedElement::ProbeSet landing_probes;
};

RealtimeModel::RealtimeModel(const EngineParameters& e, const std::vector<std::string>& active,
                             SpeedProfile speed, Options options)
    : speed_(std::move(speed)), options_(options), shaft_(std::make_unique<Shaft>()), drive_(e.camshaft.drive) {
  if (e.camshaft.journals.empty())
    throw std::invalid_argument("the camshaft has no journals: the real-time model needs them to "
                                "hold the shaft in bending (camshaft.journals)");
  if (!(options_.cutoff_hz > 0.0)) throw std::invalid_argument("realtime cut-off must be > 0 Hz");
  if (!(options_.steps_per_period > 2.0))
    throw std::invalid_argument("realtime steps per period must be > 2 (the highest retained mode sampled above its Nyquist rate)");
  speed_.reserve_for_commands();
  lubricant_ = e.lubricant;
  oil_temperature_K_ = e.lubricant.temperature_K;
  prescribed_drive_ = drive_.type == DriveType::PrescribedSpeed;
  stiffness_in_kicks_ = options_.scheme != RealtimeScheme::Trigonometric;
  const CamshaftFe fe(e.camshaft, e.cams, MassMatrix::Lumped);
  const int nodes = fe.node_count();
  Shaft& s = *shaft_;
  s.nodes = nodes;

  // Active elements, in the engine's cam order (as the reference model's layout).
  // Active elements in the order given (as the reference model's layout).
  std::vector<int> cam_of;
  for (const auto& name : active) {
    const auto it = std::find_if(e.cams.begin(), e.cams.end(), [&](const CamParameters& c) { return c.name == name; });
    if (it == e.cams.end()) throw std::invalid_argument("no cam named '" + name + "'");
    cam_of.push_back(static_cast<int>(it - e.cams.begin()));
  }
  const int nc = static_cast<int>(cam_of.size());

  // Shaft: bending planes with their journals, torsion relative to the input.
  std::vector<int> cam_y_dofs, bend_node_dof(static_cast<std::size_t>(nodes));
  for (int c : cam_of) cam_y_dofs.push_back(2 * fe.cam_nodes()[static_cast<std::size_t>(c)]);
  for (int i = 0; i < nodes; ++i) bend_node_dof[static_cast<std::size_t>(i)] = 2 * i;
  const double fc = options_.cutoff_hz;
  if (!(options_.shaft_support_factor >= 1.0))
    throw std::invalid_argument("realtime shaft_support_factor " + std::to_string(options_.shaft_support_factor) +
                                ": must be >= 1 (1: no support modes)");
  const double f_bending = fc * options_.shaft_support_factor;  // support modes between fc and it
  s.y.build(fe.bending_mass(), fe.bending_stiffness(CamshaftFe::Plane::Y), fe.bending_damping(CamshaftFe::Plane::Y), f_bending, cam_y_dofs, bend_node_dof, true);
  s.z.build(fe.bending_mass(), fe.bending_stiffness(CamshaftFe::Plane::Z), fe.bending_damping(CamshaftFe::Plane::Z), f_bending, cam_y_dofs, bend_node_dof, true);
  Eigen::MatrixXd tm = fe.torsion_mass(), tk = fe.torsion_stiffness(), tc = fe.torsion_damping();
  s.torsion_k_row0 = tk.row(0);
  s.torsion_c_row0 = tc.row(0);
  s.torsion_mass = tm.diagonal();
  std::vector<int> tors_node_dof(static_cast<std::size_t>(nodes)), cam_t_dofs;
  if (prescribed_drive_) {
    tm = remove_dofs(tm, {0});
    tk = remove_dofs(tk, {0});
    tc = remove_dofs(tc, {0});
    for (int i = 0; i < nodes; ++i) tors_node_dof[static_cast<std::size_t>(i)] = i - 1;
  } else {
    tm(0, 0) += drive_.inertia_kg_m2;
    tk(0, 0) += drive_.stiffness_Nm_rad;
    tc(0, 0) += drive_.damping_Nms_rad;
    s.torsion_mass[0] += drive_.inertia_kg_m2;
    for (int i = 0; i < nodes; ++i) tors_node_dof[static_cast<std::size_t>(i)] = i;
  }
  for (int c : cam_of) {
    const int d = tors_node_dof[static_cast<std::size_t>(fe.cam_nodes()[static_cast<std::size_t>(c)])];
    if (d < 0) throw std::invalid_argument("cam '" + e.cams[static_cast<std::size_t>(c)].name +
                                           "' sits on the driven node: the real-time model needs it inboard");
    cam_t_dofs.push_back(d);
  }
  s.torsion.build(tm, tk, tc, fc, cam_t_dofs, tors_node_dof);
  s.torsion.inertia_load = -(s.torsion.shapes.transpose() * tm.diagonal());
  cutoff_check(static_cast<int>(std::count_if(s.y.hz.begin(), s.y.hz.end(), [&](double f) { return f < fc; })),
               s.y.hz, fc, "camshaft bending");
  cutoff_check(s.torsion.modes, s.torsion.hz, fc, "camshaft torsion");
  s.y.residual_lagged = s.y.residual;
  s.y.residual_lagged.diagonal().setZero();
  s.z.residual_lagged = s.z.residual;
  s.z.residual_lagged.diagonal().setZero();
  // Not a cam's own torsional residual either: lagged, it is an explicit feedback of gain
  // R dtau/dphi (the cam torque's change with the cam's angle through the lift), which exceeds
  // 1 for Ex.2 alone on its flank (R = 1.7e-6 rad/(N m)): the static start diverged and the run
  // blew up within two steps (measured). The outputs keep it (cphi, node deviations).
  s.torsion.residual_lagged = s.torsion.residual;
  s.torsion.residual_lagged.diagonal().setZero();
  s.y.build_outputs(1.0);
  s.z.build_outputs(1.0);
  s.torsion.build_outputs(-1.0);
  // The prescribed drive's torque k_row0 . q + c_row0 . q' over the nodes, as weights on the
  // torsion coordinates, their rates and the cam torques.
  s.drive_torque_on_x = s.torsion_k_row0.tail(nodes - 1) * s.torsion.at_nodes.bottomRows(nodes - 1);
  s.drive_torque_on_v = s.torsion_c_row0.tail(nodes - 1) * s.torsion.at_nodes.bottomRows(nodes - 1);
  s.drive_torque_on_torque = -(s.torsion_k_row0.tail(nodes - 1) * s.torsion.residual_at_nodes.bottomRows(nodes - 1));
  s.output_in = Eigen::VectorXd::Zero(std::max({s.y.nodes_out.cols(), s.z.nodes_out.cols(), s.torsion.nodes_out.cols()}));
  s.cphi = Eigen::VectorXd::Zero(nc);
  for (Eigen::VectorXd* v : {&s.motion, &s.motion_rate}) *v = Eigen::VectorXd::Zero(2 * nc);
  s.motion_accel = Eigen::VectorXd::Zero(nc);
  s.loads = Eigen::VectorXd::Zero(3 * nc);
  s.cy = Eigen::VectorXd::Zero(s.y.cams_out.rows());
  s.cz = Eigen::VectorXd::Zero(s.z.cams_out.rows());

  // Profiles and contact parameters as the reference model's.
  std::map<std::string, int> profile_index;
  profiles_.reserve(e.profiles.size());
  for (const auto& [name, table] : e.profiles) {
    profile_index[name] = static_cast<int>(profiles_.size());
    profiles_.emplace_back(table);
  }
  elements_.resize(static_cast<std::size_t>(nc));
  int offset = 0;
  if (options_.landing_cutoff_hz > 0.0 && !(options_.landing_cutoff_hz > options_.cutoff_hz))
    throw std::invalid_argument("realtime landing cut-off " + std::to_string(options_.landing_cutoff_hz) +
                                " Hz: must be above the cut-off (" + std::to_string(options_.cutoff_hz) +
                                " Hz), or 0 for none");
  for (int j = 0; j < nc; ++j) {
    const CamParameters& cam = e.cams[static_cast<std::size_t>(cam_of[static_cast<std::size_t>(j)])];
    Element& el = elements_[static_cast<std::size_t>(j)];
    const ValveTrainParameters& element_p = e.valve_trains[static_cast<std::size_t>(cam_of[static_cast<std::size_t>(j)])];
    // The outputs that are linear in the state (Element::Probe's order).
    const auto element_probes = [&](const ReducedElement& rm) {
      return ReducedElement::probe_set({rm.displacement(ValveTrainElement::kTappet),
                                        rm.displacement(ValveTrainElement::kValveLower),
                                        rm.velocity(ValveTrainElement::kValveLower),
                                        rm.connection_force(ValveTrainElement::kPushrodSpring),
                                        rm.connection_force(ValveTrainElement::kSpringSegments + element_p.spring.elements - 1)});
    };
    el.name = cam.name;
    el.cam = j;
    el.cos_a = std::cos(cam.tappet_axis_angle_rad);
    el.sin_a = std::sin(cam.tappet_axis_angle_rad);
    el.profile = &profiles_[static_cast<std::size_t>(profile_index.at(cam.profile))];
    el.lobe_centre_rad = cam.lobe_centre_cam_angle_rad;
    // The shaft's dropped-mode flexibility at this cam along the tappet axis, in series with
    // the cam contact: the contact stiffness k becomes k / (1 + k r).
    ValveTrainParameters p = e.valve_trains[static_cast<std::size_t>(cam_of[static_cast<std::size_t>(j)])];
    const double r = el.cos_a * el.cos_a * s.y.residual(j, j) + el.sin_a * el.sin_a * s.z.residual(j, j);
    const double k = p.contacts.cam_tappet_stiffness_N_m;
    p.contacts.cam_tappet_stiffness_N_m = k / (1.0 + k * r);
    for (int b = 0; b < Element::kBases; ++b) {
      el.bases[b] = std::make_unique<ReducedElement>(p, fc, b != Element::kOpen, /*seat_by_impact=*/true,
                                                     /*tappet_free=*/b == Element::kFree);
      el.probes[b] = element_probes(*el.bases[b]);
    }
    for (int from = 0; from < Element::kBases; ++from)
      for (int to = 0; to < Element::kBases; ++to)
        if (to != from) el.projection[from][to] = el.bases[from]->projection_to(*el.bases[to]);
    if (options_.landing_cutoff_hz > 0.0) {
      el.lander = std::make_unique<ValveLanding>(p, options_.landing_cutoff_hz, options_.landing_steps_per_period,
                                                 options_.landing_output_below_hz, options_.landing_pushrod_contacts);
      const ReducedElement& lm = el.lander->model();
      el.to_landing = el.bases[Element::kOpen]->projection_to(lm);
      for (int b = 0; b < Element::kBases; ++b) el.from_landing[b] = lm.projection_to(*el.bases[b]);
      el.landing_probes = element_probes(lm);
    }
    el.model = el.bases[0].get();
    el.slots = 0;
    for (const auto& b : el.bases) el.slots = std::max(el.slots, b->modes());
    el.tappet_free_deceleration_m_s2 = p.rocker.return_preload_N / el.bases[Element::kFree]->tappet_side_mass_kg();
    for (auto& per_base : el.base_flows)
      for (auto& per_step : per_base) per_step.resize(static_cast<std::size_t>(el.slots));
    el.spring_preload_N = p.spring.preload_N;
    const ValveOnSeat valve = valve_on_seat(el.model->full());
    el.seat_restitution = seat_restitution(valve);
    el.seat_deceleration_m_s2 = p.spring.preload_N / (valve.lower_mass_kg + valve.upper_mass_kg);
    el.offset = offset;
    offset += el.slots;
    const auto& ct = el.model->full().connections()[ValveTrainElement::kCamTappet];
    el.contact = cam_tappet_parameters(e, cam, ContactLaw::make(ct.stiffness, ct.damping, p.spring.preload_N * p.rocker.ratio));
    layout_.element_names.push_back(el.name);
  }
  s.y.offset = offset;
  s.z.offset = s.y.offset + s.y.modes;
  s.torsion.offset = s.z.offset + s.z.modes;
  n_ = s.torsion.offset + s.torsion.modes;
  for (auto* v : {&x_, &v_, &a_, &v_pred_, &shaft_accel_}) v->assign(static_cast<std::size_t>(n_), 0.0);
  support_.assign(static_cast<std::size_t>(n_), 0);
  for (const ShaftPart* part : {&s.y, &s.z})
    for (int i = 0; i < part->modes; ++i)
      if (part->hz[static_cast<std::size_t>(i)] >= fc) support_[static_cast<std::size_t>(part->offset + i)] = 1;
  // Each coordinate's own stiffness and damping, integrated exactly by the step's flow.
  own_stiffness_.assign(static_cast<std::size_t>(n_), 0.0);
  own_damping_.assign(static_cast<std::size_t>(n_), 0.0);
  for (Flows& f : flows_) {
    for (auto* c : {&f.xx, &f.xv, &f.vx, &f.vv, &f.half_kick}) c->assign(static_cast<std::size_t>(n_), 0.0);
    f.inverse_mass.assign(static_cast<std::size_t>(n_), 1.0);
  }
  double c_coupling = 0.0;  // the damping left explicit: between modes
  const std::size_t blocks = (elements_.size() + ContactBalanceLanes::kLanes - 1) / ContactBalanceLanes::kLanes;
  balance_lanes_.resize(blocks);  // lanes past the last element stay idle
  balance_state_.resize(blocks);
  for (auto& el : elements_) {
    load_base(el);
    for (const auto& b : el.bases) c_coupling = std::max(c_coupling, b->coupling_damping_bound());
  }
  for (ShaftPart* part : {&s.y, &s.z, &s.torsion}) {
    part->damping = 0.5 * (part->damping + part->damping.transpose()).eval();
    part->damping_coupling = part->damping;
    part->damping_coupling.diagonal().setZero();
    c_coupling = std::max(c_coupling, part->damping_coupling.cwiseAbs().rowwise().sum().maxCoeff());
    for (int i = 0; i < part->modes; ++i) {
      own_stiffness_[static_cast<std::size_t>(part->offset + i)] = part->omega2[i];
      own_damping_[static_cast<std::size_t>(part->offset + i)] = part->damping(i, i);
    }
  }
  {
    const int so = s.y.offset, ns = n_ - so;
    s.motion_on_modes = Eigen::MatrixXd::Zero(2 * nc, ns);
    s.motion_on_loads = Eigen::MatrixXd::Zero(2 * nc, 3 * nc);
    s.modal_load = Eigen::MatrixXd::Zero(ns, 3 * nc);
    s.damping_all = Eigen::MatrixXd::Zero(ns, ns);
    s.damping_coupling_all = Eigen::MatrixXd::Zero(ns, ns);
    s.omega2_all = Eigen::VectorXd::Zero(ns);
    s.inertia_load_all = Eigen::VectorXd::Zero(ns);
    const int oy = s.y.offset - so, oz = s.z.offset - so, ot = s.torsion.offset - so;
    for (int j = 0; j < nc; ++j) {
      const Element& el = elements_[static_cast<std::size_t>(j)];
      s.motion_on_modes.block(j, oy, 1, s.y.modes) = el.cos_a * s.y.at_cams.row(j);
      s.motion_on_modes.block(j, oz, 1, s.z.modes) = el.sin_a * s.z.at_cams.row(j);
      s.motion_on_modes.block(nc + j, ot, 1, s.torsion.modes) = s.torsion.at_cams.row(j);
      s.motion_on_loads.block(j, 0, 1, nc) = el.cos_a * s.y.residual_lagged.row(j);
      s.motion_on_loads.block(j, nc, 1, nc) = el.sin_a * s.z.residual_lagged.row(j);
      s.motion_on_loads.block(nc + j, 2 * nc, 1, nc) = -s.torsion.residual_lagged.row(j);
    }
    const int off[3] = {oy, oz, ot};
    const ShaftPart* parts[3] = {&s.y, &s.z, &s.torsion};
    for (int k = 0; k < 3; ++k) {
      const ShaftPart& p = *parts[k];
      s.modal_load.block(off[k], k * nc, p.modes, nc) = (k == 2 ? -1.0 : 1.0) * p.at_cams.transpose();
      s.damping_all.block(off[k], off[k], p.modes, p.modes) = p.damping;
      s.damping_coupling_all.block(off[k], off[k], p.modes, p.modes) = p.damping_coupling;
      s.omega2_all.segment(off[k], p.modes) = p.omega2;
    }
    s.inertia_load_all.segment(ot, s.torsion.modes) = s.torsion.inertia_load;
    s.normal_on_modes = s.motion_on_modes.topRows(nc);
  }

  retained_.bending_y_hz = s.y.hz;
  retained_.bending_z_hz = s.z.hz;
  retained_.torsion_hz = s.torsion.hz;
  if (!elements_.empty()) {
    const auto& om = elements_[0].model->basis().omega_rad_s;
    for (int i = 0; i < om.size(); ++i) retained_.element_hz.push_back(om[i] / (2 * M_PI));
    if (const ValveLanding* l = elements_[0].lander.get()) {
      const auto& ol = l->model().basis().omega_rad_s;
      for (int i = 0; i < ol.size(); ++i) retained_.landing_hz.push_back(ol[i] / (2 * M_PI));
      retained_.landing_substep_s = l->max_substep_s();
    }
  }
  double high = 0.0, high_support = 0.0;
  for (const auto* list : {&retained_.element_hz, &retained_.torsion_hz})
    for (double f : *list) high = std::max(high, f);
  for (const auto* list : {&retained_.bending_y_hz, &retained_.bending_z_hz})
    for (double f : *list) {
      double& top = f < fc ? high : high_support;  // support modes from fc on, as support_
      top = std::max(top, f);
    }
  for (const auto& el : elements_)
    for (const auto& b : el.bases) high = std::max(high, b->highest_retained_hz());
  retained_.highest_hz = high;
  retained_.highest_support_hz = high_support;
  retained_.coordinates = n_;
  // The damping between modes is taken at a predicted velocity (explicit): it needs h c < 2
  // for its largest row sum c (a bound of its spectral radius); kept at 1/4 of that.
  retained_.coupling_damping_1_s = c_coupling;
  const double h_freq = 1.0 / (options_.steps_per_period * high);
  const double h_damp = c_coupling > 0.0 ? 0.5 / c_coupling : h_freq;
  const double w_support = 2 * M_PI * high_support;  // plain Verlet: w h < 2, kept at 1.6
  const double h_support = w_support > 0.0 ? 1.6 / w_support : h_freq;
  step_ = options_.step_s > 0.0 ? options_.step_s : std::min({h_freq, h_damp, h_support});
  // Beyond these a step would only blow up: Verlet needs w h < 2; the matched scheme w h < pi
  // (its mass scaling grows without bound there); the trigonometric scheme w h < pi (the kicks
  // would alias onto the mode: the impulse method's resonance); the explicit damping between
  // modes h c < 2.
  const double w_high = 2 * M_PI * high;
  const double h_limit = std::min({options_.scheme == RealtimeScheme::Verlet ? 2.0 / w_high : M_PI / w_high,
                                   c_coupling > 0.0 ? 2.0 / c_coupling : 1e300,
                                   w_support > 0.0 ? 2.0 / w_support : 1e300});
  if (step_ >= h_limit)
    throw std::invalid_argument("realtime step " + std::to_string(step_ * 1e6) + " us is beyond the "
                                "stability limit of " + std::to_string(h_limit * 1e6) + " us of the " +
                                to_string(options_.scheme) + " scheme (highest retained mode " +
                                std::to_string(high) + " Hz" +
                                (high_support > 0.0 ? ", the shaft's support modes to " + std::to_string(high_support) + " Hz"
                                                    : std::string()) +
                                "); the default step is " +
                                std::to_string(std::min({h_freq, h_damp, h_support}) * 1e6) + " us");

  layout_.model_name = "realtime";
  char desc[600], window[96] = "", support[96] = "", landing[200] = "";
  if (options_.opening_window_s > 0.0)
    std::snprintf(window, sizeof window, ", halved for %.2g ms after each valve opening", options_.opening_window_s * 1e3);
  if (high_support > 0.0)
    std::snprintf(support, sizeof support, "; the shaft's bending modes to %.0f Hz as support modes", high_support);
  if (!retained_.landing_hz.empty())
    std::snprintf(landing, sizeof landing,
                  "; each valve's landing on its seat on a %.0f Hz base (%zu modes, highest %.0f Hz), "
                  "sub-stepped at %.1f us or less",
                  options_.landing_cutoff_hz, retained_.landing_hz.size(), retained_.landing_hz.back(),
                  retained_.landing_substep_s * 1e6);
  std::snprintf(desc, sizeof desc,
                "realtime: modal reduction of the reference model below %.0f Hz (%d coordinates, "
                "highest retained %.0f Hz%s), %s scheme, fixed steps of at most %.1f us (equal ones to each "
                "output sample%s)%s",
                options_.cutoff_hz, n_, high, support, to_string(options_.scheme), step_ * 1e6, window, landing);
  layout_.model_description = desc;
  layout_.node_positions_m = fe.node_positions_m();
  step_start_ = std::make_unique<StepStart>();
  step_start_->elements.resize(elements_.size());
  step_start_->landing.resize(elements_.size());
  step_start_->watched.resize(elements_.size());
  step_start_->shaft_accel.assign(static_cast<std::size_t>(n_), 0.0);
  reset(0.0);
  save_step_start();  // sized once: a step allocates nothing
}

RealtimeModel::~RealtimeModel() = default;

const char* RealtimeModel::simd_variant() { return kernels::variant(); }

void RealtimeModel::set_oil_temperature(double temperature_K) {
  oil_temperature_K_ = temperature_K;
  const double eta = viscosity_at(lubricant_, temperature_K);
  for (auto& el : elements_) el.contact.viscosity_Pa_s = eta;
}

void RealtimeModel::set_engaged(std::size_t element, bool engaged) {
  elements_.at(element).engage_request = engaged;
}

bool RealtimeModel::engaged(std::size_t element) const { return elements_.at(element).engaged; }

void RealtimeModel::restart(double t, const DriveState& drive) {
  speed_ = SpeedProfile::constant(drive.speed_rad_s, drive.angle_rad - drive.speed_rad_s * t);
  speed_.reserve_for_commands();
  reset(t);
}

const char* to_string(RealtimeScheme s) {
  switch (s) {
    case RealtimeScheme::Verlet: return "verlet";
    case RealtimeScheme::MatchedVerlet: return "matched-verlet";
    case RealtimeScheme::Trigonometric: return "trigonometric";
  }
  return "?";
}

VT_CLONES [[gnu::flatten]] void RealtimeModel::evaluate(double t, const double* x, const double* v, double* a, bool coupling_only) {
  ++evaluations_;
  Shaft& s = *shaft_;
  const DriveState drive = speed_.at(t);
  // Shaft motion at the cams: retained modes plus the other cams' last loads.
  const int so = s.y.offset, ns = n_ - so, nc = static_cast<int>(elements_.size());
  constexpr int kLanes = ContactBalanceLanes::kLanes;
  kernels::matvec_pair(2 * nc, ns, s.motion_on_modes.data(), x + so, v + so, s.motion.data(), s.motion_rate.data());
  mv(s.motion_on_loads, s.loads.data(), s.motion.data(), 1.0, true);
  if (options_.shaft_inertia_at_cams)  // else it stays zero
    mv(s.normal_on_modes, shaft_accel_.data() + so, s.motion_accel.data());
  for (auto& el : elements_) {
    const int j = el.cam;
    const double wn = s.motion[j], wn_rate = s.motion_rate[j];
    const double phi = s.motion[nc + j], phi_rate = s.motion_rate[nc + j];
    // Linearised: every lobe at its centre, the input at rest (the reference's modal analysis).
    el.lift = el.profile->at(linearising_ ? phi : drive.angle_rad + phi - el.lobe_centre_rad, el.profile_hint);
    // A lifter switches only unloaded, on the base circle (lift below a micron); disengaged,
    // the tappet sees the base circle whatever the lobe does.
    if (el.engaged != el.engage_request && std::abs(el.lift.lift_m) < 1e-6) el.engaged = el.engage_request;
    el.cam_lift_m = el.lift.lift_m;
    if (!el.engaged) el.lift = CamLift{};
    el.w_local = linearising_ ? 0.0 : drive.speed_rad_s + phi_rate;
    el.u = el.lift.lift_m + wn;
    el.u_dot = quasi_static_ ? 0.0 : el.lift.velocity_m_rad * el.w_local + wn_rate;
    // The input's acceleration: the cam's, and with the valve off its seat the shaft's along
    // the tappet axis, the previous step's (the dropped modes' inertia rides on the shaft at
    // the cam too: without it the shaft-element modes were 1.2-1.6 % high). Not in the seated
    // base: there, with the lash open, the light tappet side's share of it taken explicitly
    // diverged at cut-offs of 0.8 and 1.5 kHz (measured), and its lobe is on the base circle.
    el.u_ddot = quasi_static_ ? 0.0 : el.lift.pseudo_accel_m_rad2 * el.w_local * el.w_local +
                                          el.lift.velocity_m_rad * drive.accel_rad_s2;
    el.u_ddot_shaft = el.base == 0 ? s.motion_accel[j] : 0.0;
    el.u_ddot += el.u_ddot_shaft;
    // The element's evaluation (ReducedElement::evaluate, or coupling with coupling_only) in
    // its three parts, the contact balances four elements at a time. A landing element's lane
    // keeps its last inputs, already solved: it converges at once (land() steps it instead).
    if (!el.landing || quasi_static_)
      el.model->balance_inputs(x + el.offset, v + el.offset, el.u, el.u_dot, el.u_ddot, el.u_ddot_shaft, el.forces,
                               balance_state_[static_cast<std::size_t>(j / kLanes)], j % kLanes);
  }
  for (std::size_t b = 0; b < balance_lanes_.size(); ++b)
    solve_contact_balance(balance_lanes_[b], balance_state_[b], ReducedElement::kNewtonTolerance_N,
                          ReducedElement::kNewtonIterations);
  for (auto& el : elements_) {
    const int j = el.cam;
    if (el.landing && !quasi_static_) {  // its slots rest at zero (enter_landing)
      land(el, t);
      std::fill(a + el.offset, a + el.offset + el.slots, 0.0);
    } else {
      el.forces = ReducedElement::forces_of(balance_state_[static_cast<std::size_t>(j / kLanes)], j % kLanes);
      el.model->accelerations(x + el.offset, v + el.offset, el.u, el.u_dot, el.forces.correction_N.data(),
                              a + el.offset, !coupling_only || stiffness_in_kicks_, !coupling_only);
    }
    el.input_t = t;
    el.input[0] = el.u;
    el.input[1] = el.u_dot;
    el.input[2] = el.u_ddot;
    const double fn = el.forces.contact_N[0];
    el.lub.normal_force = fn;
    cam_tappet_lubrication<double>(el.contact, el.lift.lift_m, el.lift.velocity_m_rad,
                                   el.lift.pseudo_accel_m_rad2, el.w_local, fn,
                                   quasi_static_ ? el.lub.film_dh_m : el.film, el.lub);
    el.rho = el.contact.base_circle_radius_m + el.lift.lift_m + el.lift.pseudo_accel_m_rad2;
    const double ff = el.lub.friction_force;
    // The contact pushes the shaft away from the tappet (-n); friction along t = (-sin, cos).
    s.loads[j] = -el.cos_a * fn + el.sin_a * ff;
    s.loads[nc + j] = -el.sin_a * fn - el.cos_a * ff;
    s.loads[2 * nc + j] = el.lub.cam_torque;
  }
  double* as = a + so;
  mv(s.modal_load, s.loads.data(), as);
  if (!linearising_)
    for (int i = 0; i < ns; ++i) as[i] += s.inertia_load_all[i] * drive.accel_rad_s2;
  mv(coupling_only ? s.damping_coupling_all : s.damping_all, v + so, as, -1.0, true);
  if (coupling_only && !stiffness_in_kicks_) return;
  for (int i = 0; i < ns; ++i) as[i] -= s.omega2_all[i] * x[so + i];
}

void RealtimeModel::load_base(Element& el) {
  constexpr int kLanes = ContactBalanceLanes::kLanes;
  el.model->balance_lane(balance_lanes_[static_cast<std::size_t>(el.cam / kLanes)], el.cam % kLanes);
  for (int k = 0; k < 2; ++k)
    if (flows_[k].h > 0.0)
      for (int i = 0; i < el.slots; ++i)
        flows_[k].set(static_cast<std::size_t>(el.offset + i), el.base_flows[el.base][k][static_cast<std::size_t>(i)]);
}

RealtimeModel::FlowCoefficients RealtimeModel::flow_of(double omega2, double damping, double h, bool support) const {
  // The shaft's support modes unscaled: RealtimeModelOptions::shaft_support_factor.
  const auto k = ModalFlow::kicked(omega2, damping, h, options_.scheme == RealtimeScheme::MatchedVerlet && !support,
                                   stiffness_in_kicks_);
  return {k.flow.xx, k.flow.xv, k.flow.vx, k.flow.vv, k.half_kick, k.inverse_mass};
}

const RealtimeModel::Flows& RealtimeModel::flows_for(double h) {
  // advance_to's equal steps differ in rounding only.
  for (int k : {last_flows_, 1 - last_flows_})
    if (std::abs(h - flows_[k].h) <= 1e-9 * h) return flows_[last_flows_ = k];
  const int k = last_flows_ = 1 - last_flows_;  // the other one, least recently used
  Flows& f = flows_[k];
  f.h = h;
  for (int i = shaft_->y.offset; i < n_; ++i) {
    const auto j = static_cast<std::size_t>(i);
    f.set(j, flow_of(own_stiffness_[j], own_damping_[j], h, support_[j] != 0));
  }
  for (auto& el : elements_) {
    for (int b = 0; b < Element::kBases; ++b) {
      const ReducedElement& m = *el.bases[b];
      const auto stiffness = m.modal_stiffness();
      const auto damping = m.modal_damping_diagonal();
      for (int i = 0; i < el.slots; ++i)
        el.base_flows[b][k][static_cast<std::size_t>(i)] =
            i < m.modes() ? flow_of(stiffness[i], damping[i], h) : flow_of(0.0, 0.0, h);
    }
    for (int i = 0; i < el.slots; ++i)
      f.set(static_cast<std::size_t>(el.offset + i), el.base_flows[el.base][k][static_cast<std::size_t>(i)]);
  }
  return f;
}

void RealtimeModel::set_base(Element& el, int base, bool project) {
  if (base == el.base) return;
  const auto off = static_cast<std::size_t>(el.offset);
  double* x = x_.data() + off;
  double* v = v_.data() + off;
  double probe[Element::kProbes];
  if (project) {
    el.model->measure(el.probes[el.base], x, v, el.u, el.u_dot, el.u_ddot, el.forces, probe);
    el.seat_impulse_m_s -= probe[Element::kValveVel];
    double eta[ReducedElement::kMaxModes], eta_dot[ReducedElement::kMaxModes];
    ReducedElement::project(el.projection[el.base][base], el.model->modes(), x, v, el.u, el.u_dot, el.u_ddot,
                            el.forces, eta, eta_dot);
    const int m = el.bases[base]->modes();
    for (int i = 0; i < el.slots; ++i) {
      x[i] = i < m ? eta[i] : 0.0;
      v[i] = i < m ? eta_dot[i] : 0.0;
    }
  } else {
    std::fill(x, x + el.slots, 0.0);
    std::fill(v, v + el.slots, 0.0);
  }
  start_in_base(el, base);
  if (project) {
    el.model->measure(el.probes[el.base], x, v, el.u, el.u_dot, el.u_ddot, el.forces, probe);
    el.seat_impulse_m_s += probe[Element::kValveVel];
  }
}

void RealtimeModel::start_in_base(Element& el, int base) {
  const auto off = static_cast<std::size_t>(el.offset);
  el.base = base;
  el.model = el.bases[base].get();
  load_base(el);
  // The first kick keeps the old base's input acceleration, onto the seated base too, whose
  // evaluations leave out the shaft's share (evaluate): taken out here as well, In.2's peak
  // force at 700 r/min with eight elements went from +4.3 +- 0.3 to +4.8 +- 0.2 % and the
  // 1100 r/min bending from 7 of 8 elements within 5 % to 4 (make fidelity, measured).
  double* a = a_.data() + off;
  std::fill(a, a + el.slots, 0.0);
  el.forces = el.model->coupling(x_.data() + off, v_.data() + off, el.u, el.u_dot, el.u_ddot, a, stiffness_in_kicks_,
                                 ReducedElement::Forces(), el.u_ddot_shaft);
}

double RealtimeModel::valve_point_accel(const Element& el) const {
  const double* inverse_mass =
      options_.scheme == RealtimeScheme::MatchedVerlet ? flows_[last_flows_].inverse_mass.data() + el.offset : nullptr;
  return el.model->valve_accel_from_coupling(x_.data() + el.offset, v_.data() + el.offset, a_.data() + el.offset,
                                             stiffness_in_kicks_, el.u_ddot, inverse_mass);
}

double RealtimeModel::centred_valve_accel(Element& el) {
  const double h = last_step_;
  if (!el.landing) {
    const double a = valve_point_accel(el);
    if (std::isnan(el.valve_back_half_m_s) || !(h > 0.0)) return a;
    return el.valve_back_half_m_s / h + 0.5 * a;
  }
  const ValveLanding::Input in = el.landing_input();
  ValveLanding& lander = *el.lander;
  if (std::isnan(el.valve_back_half_m_s) || !(h > 0.0)) return lander.valve_acceleration(el.landing_state, in);
  const double ahead =
      lander.valve_velocity_ahead(el.landing_state, 0.5 * h, in, el.landing_ahead) - lander.valve_velocity(el.landing_state, in);
  return (el.valve_back_half_m_s + ahead) / h;
}

double RealtimeModel::valve_velocity(const Element& el) const {
  if (el.landing) return el.lander->valve_velocity(el.landing_state, el.landing_input());
  double probe[Element::kProbes];
  el.model->measure(el.probes[el.base], x_.data() + el.offset, v_.data() + el.offset, el.u, el.u_dot, el.u_ddot,
                    el.forces, probe);
  return probe[Element::kValveVel];
}

bool RealtimeModel::lands_within(const Element& el, double h) const {
  // The seat's gap (its compression negated) and how fast it closes, at the step's end.
  const double gap = -el.forces.compression_m[2], closing = el.forces.compression_rate_m_s[2];
  // Not on the opening flank (the lobe rising): there the valve's ringing can turn it toward
  // the seat it has just left, without its reaching it. (The lobe's own rate: u' carries the
  // shaft's bending rate too, whose sign on the base circle is the shaft's.)
  return el.lander && el.base == Element::kOpen && !(el.lift.velocity_m_rad > 0.0) && closing > 0.0 && gap >= 0.0 &&
         gap < options_.landing_entry_steps * h * closing;
}

void RealtimeModel::enter_landing(Element& el) {
  const auto off = static_cast<std::size_t>(el.offset);
  el.lander->start(el.landing_state, el.to_landing, el.model->modes(), x_.data() + off, v_.data() + off, el.forces,
                   el.landing_input());
  for (auto* state : {&x_, &v_, &a_}) std::fill(state->begin() + el.offset, state->begin() + el.offset + el.slots, 0.0);
  el.forces = el.landing_state.forces;
  el.landing = true;
  el.landing_since_t = el.landing_retry_t = t_;
  ++landings_;
  el.seat_held_since_t = el.forces.contact_N[2] > 0.0 ? t_ : NAN;
}

VT_CLONES void RealtimeModel::land(Element& el, double t) {
  const double t0 = el.input_t, span = t - t0;
  if (!(span > 0.0)) {  // an evaluation at the same time: the landing's forces as they are
    el.forces = el.landing_state.forces;
    return;
  }
  ValveLanding& lander = *el.lander;
  const int n = lander.substeps(span);
  const double hs = span / n;
  const double u0 = el.input[0], v0 = el.input[1] * span, u1 = el.u, v1 = el.u_dot * span;
  // The valve's velocity at the step's middle (between the sub-steps around it), for the
  // back half of the sample's centred window (output()).
  const int before_middle = n / 2;
  const ValveLanding::Input at_start{el.input[0], el.input[1], el.input[2], el.u_ddot_shaft};
  double v_before_middle = before_middle == 0 ? lander.valve_velocity(el.landing_state, at_start) : 0.0;
  double v_middle = NAN;
  for (int k = 1; k <= n; ++k) {
    ValveLanding::Input in = el.landing_input();
    const double tk = k == n ? t : t0 + k * hs;
    if (k < n) {
      // The input between the step's ends: the cubic through their lifts and rates (the lift
      // and the shaft's motion at the cam are smooth over a step; the acceleration linear).
      const double r = static_cast<double>(k) / n, r2 = r * r, r3 = r2 * r;
      in.u = (2 * r3 - 3 * r2 + 1) * u0 + (r3 - 2 * r2 + r) * v0 + (3 * r2 - 2 * r3) * u1 + (r3 - r2) * v1;
      in.u_dot = ((6 * r2 - 6 * r) * (u0 - u1) + (3 * r2 - 4 * r + 1) * v0 + (3 * r2 - 2 * r) * v1) / span;
      in.u_ddot = el.input[2] + r * (el.u_ddot - el.input[2]);
    }
    lander.substep(el.landing_state, hs, in);
    if (k == before_middle) v_before_middle = lander.valve_velocity(el.landing_state, in);
    if (k == before_middle + 1) {
      const double past = 0.5 * n - before_middle;  // of a sub-step: 0 (n even) or 1/2
      v_middle = v_before_middle + past * (lander.valve_velocity(el.landing_state, in) - v_before_middle);
    }
    if (!(el.landing_state.forces.contact_N[2] > 0.0))
      el.seat_held_since_t = NAN;
    else if (std::isnan(el.seat_held_since_t))
      el.seat_held_since_t = tk;
  }
  el.forces = el.landing_state.forces;
  el.valve_back_half_m_s = lander.valve_velocity(el.landing_state, el.landing_input()) - v_middle;
}

void RealtimeModel::keep_back_half(Element& el, double h) const {
  if (std::isnan(el.valve_back_half_m_s)) el.valve_back_half_m_s = 0.5 * h * valve_point_accel(el);
}

int RealtimeModel::landing_done(const Element& el, double h) const {
  // Not while the pushrod is off the tappet or the rocker: the other bases hold those
  // contacts closed, and projected onto one the parts would be pulled together at once.
  if (!el.lander->pushrod_contacts_closed(el.landing_state, el.landing_input())) return -1;
  const ReducedElement::Forces& f = el.landing_state.forces;
  const bool seated = f.contact_N[2] > 0.0;
  if (!seated) {  // off its seat: a flight long enough for the open base
    const double leaving = -f.compression_rate_m_s[2];
    if (leaving > 0.0 && 2.0 * leaving / el.seat_deceleration_m_s2 >= options_.landing_flight_steps * h)
      return Element::kOpen;
  } else if (t_ - el.seat_held_since_t >= options_.landing_settle_s) {
    return Element::kSeated;
  }
  return -1;
}

bool RealtimeModel::leave_landing(Element& el, int base, bool forced) {
  const auto off = static_cast<std::size_t>(el.offset);
  const double vv = valve_velocity(el);
  const ValveLanding::State& ls = el.landing_state;
  double eta[ReducedElement::kMaxModes], eta_dot[ReducedElement::kMaxModes];
  ReducedElement::project(el.from_landing[base], el.lander->model().modes(), ls.eta.data(), ls.eta_dot.data(), el.u,
                          el.u_dot, el.u_ddot, ls.forces, eta, eta_dot);
  const int m = el.bases[base]->modes();
  for (int i = 0; i < el.slots; ++i) {
    x_[off + static_cast<std::size_t>(i)] = i < m ? eta[i] : 0.0;
    v_[off + static_cast<std::size_t>(i)] = i < m ? eta_dot[i] : 0.0;
  }
  el.landing = false;
  start_in_base(el, base);
  // Not where the base's modes would lose the valve's motion: the stem's and seat's modes,
  // still ringing, carry a share of its velocity that the base drops (after a bounce into the
  // rocker, 43 % of it; measured on In.2 at 700 r/min).
  if (!forced && base == Element::kOpen && !(std::abs(valve_velocity(el) - vv) <= options_.landing_leave_speed_m_s)) {
    for (auto* state : {&x_, &v_, &a_}) std::fill(state->begin() + el.offset, state->begin() + el.offset + el.slots, 0.0);
    el.landing = true;  // (the base is the open one, as while it lands)
    el.forces = ls.forces;
    return false;
  }
  return true;
}

int RealtimeModel::seat_base(const Element& el) {
  // Open base: seated once the valve is through its seat; seated base: while the seat carries load.
  if (el.base == Element::kOpen) return el.forces.compression_m[2] > 0.0 ? Element::kSeated : Element::kOpen;
  return el.forces.contact_N[2] > 0.0 ? Element::kSeated : Element::kOpen;
}

int RealtimeModel::contact_base(const Element& el, double h) const {
  if (el.base == Element::kOpen) return seat_base(el);
  if (!(el.forces.contact_N[2] > 0.0)) return Element::kOpen;  // the valve left its seat
  if (el.base == Element::kFree)  // back on the seated base once the tappet is on its cam
    return el.forces.compression_m[0] > 0.0 ? Element::kSeated : Element::kFree;
  // Seated: the tappet flies on the tappet-free base if it is leaving its cam fast enough for
  // a flight of tappet_flight_steps against its return preload (2 v / a); shorter flights
  // stay with the seated base's contact balance (RealtimeModelOptions::tappet_flight_steps).
  if (!(options_.tappet_flight_steps > 0.0) || el.forces.contact_N[0] > 0.0) return Element::kSeated;
  const double leaving = -el.forces.compression_rate_m_s[0];
  const double a = el.tappet_free_deceleration_m_s2;
  return leaving > 0.0 && (a <= 0.0 || 2.0 * leaving / a >= options_.tappet_flight_steps * h) ? Element::kFree
                                                                                          : Element::kSeated;
}

void RealtimeModel::contact_switches(double h) {
  // Each velocity change at the seat is reported as the impulse it is (output()). The valve's
  // modes carry the stem only up to the cut-off: its bounce is given by the restitution, not
  // integrated.
  for (auto& el : elements_) {
    if (el.landing) {
      if (t_ >= el.landing_retry_t)
        if (const int base = landing_done(el, h); base >= 0) {
          if (leave_landing(el, base, false)) continue;
          el.landing_retry_t = t_ + kLandingRetry_s;
        }
      if (t_ - el.landing_since_t >= options_.landing_max_s)
        leave_landing(el, el.landing_state.forces.contact_N[2] > 0.0 ? Element::kSeated : Element::kOpen, true);
      continue;
    }
    if (lands_within(el, h)) {
      keep_back_half(el, h);
      enter_landing(el);
      continue;
    }
    const int base = contact_base(el, h);
    if (base == el.base) continue;
    if (options_.seat_bounces && el.base == Element::kOpen) {  // the valve reached its seat
      const auto off = static_cast<std::size_t>(el.offset);
      double probe[Element::kProbes];
      el.model->measure(el.probes[0], x_.data() + off, v_.data() + off, el.u, el.u_dot, el.u_ddot, el.forces, probe);
      const double arrival = -probe[Element::kValveVel];
      if (!(arrival > 0.0)) continue;  // through the seat, but already leaving it
      // A bounce the step resolves (its flight against the spring's preload, 2 e v / a, at
      // least a step long) gives the velocity back: the valve leaves the seat again. Slower
      // arrivals are plastic, the valve stays on its seat (the seated base).
      if (2.0 * el.seat_restitution * arrival / el.seat_deceleration_m_s2 >= h) {
        keep_back_half(el, h);
        const double change = (1.0 + el.seat_restitution) * arrival;
        el.model->add_valve_impulse(v_.data() + off, change);
        el.seat_impulse_m_s += change;
        el.forces = el.model->coupling(x_.data() + off, v_.data() + off, el.u, el.u_dot, el.u_ddot, a_.data() + off,
                                       stiffness_in_kicks_, el.forces, el.u_ddot_shaft);
        continue;
      }
    }
    keep_back_half(el, h);
    set_base(el, base, true);
  }
}

VT_CLONES void RealtimeModel::update_films(double h) {
  for (auto& el : elements_) {
    if (!(el.lub.normal_force > 0.0) || !(el.rho > 0.0)) continue;  // separated: film held
    const double target = el.lub.film_dh_m;
    if (h != el.film_decay_step) {  // the step is fixed: its relaxation factor once
      el.film_decay_step = h;
      el.film_decay = std::exp(-h / el.contact.track_time_s);
    }
    const double relaxed = target + (el.film - target) * el.film_decay;
    // Thinning is limited by the squeeze film, h' >= -K h^1.5, whose solution is exact:
    // h^-1/2 grows by K t / 2 (an explicit step of it thins too fast at a 50 us step).
    if (target < el.film) {
      const double squeezed = 1.0 / (1.0 / std::sqrt(el.film) + 0.5 * el.lub.squeeze_coefficient * h);
      el.film = std::max(relaxed, squeezed * squeezed);
    } else {
      el.film = relaxed;
    }
    el.film = std::max(el.film, 1e-9);
  }
}

VT_CLONES void RealtimeModel::store_shaft_accelerations(const double* v) {
  const Shaft& s = *shaft_;
  for (int i = s.y.offset; i < n_; ++i) {
    const auto k = static_cast<std::size_t>(i);
    shaft_accel_[k] = (a_[k] - own_damping_[k] * v[k] - (stiffness_in_kicks_ ? 0.0 : own_stiffness_[k] * x_[k])) *
                      flows_[last_flows_].inverse_mass[k];
  }
}

VT_CLONES bool RealtimeModel::step(double h) {
  // Kick, exact flow of each coordinate's own damping (and, in the trigonometric scheme, its
  // stiffness), kick (modal_flow.h). a_ holds the kicked accelerations of the last evaluation.
  const Flows& f = flows_for(h);
  // The velocity-dependent coupling is taken at the predicted velocity v_pred_.
  kernels::kick_and_flow(n_, f.xx.data(), f.xv.data(), f.vx.data(), f.vv.data(), f.half_kick.data(),
                         a_.data(), x_.data(), v_.data(), v_pred_.data());
  t_ += h;
  last_step_ = h;
  for (auto& el : elements_) el.valve_back_half_m_s = NAN;
  evaluate(t_, x_.data(), v_pred_.data(), a_.data(), true);
  if (options_.shaft_inertia_at_cams) store_shaft_accelerations(v_pred_.data());
  const double check = kernels::closing_kick(n_, f.half_kick.data(), a_.data(), v_.data());
  update_films(h);
  contact_switches(h);
  ++steps_;
  if (!std::isfinite(check)) {
    // Where it started, as far as it can be told: an element's contact (its force, film,
    // friction: a bad input such as the oil temperature enters there), then its modes, then the shaft.
    for (const auto& el : elements_)
      if (!std::isfinite(el.forces.contact_N[0]) || !std::isfinite(el.film) || !std::isfinite(el.lub.friction_force) ||
          !std::isfinite(el.lub.cam_torque)) {
        char what[200];
        std::snprintf(what, sizeof what, "cam-tappet contact (normal force %g N, film %g m, friction %g N)",
                      el.forces.contact_N[0], el.film, el.lub.friction_force);
        failure_ = "non-finite " + std::string(what) + " of " + el.name + " at t = " + std::to_string(t_) + " s";
        return false;
      }
    for (const auto& el : elements_)
      for (int i = 0; i < el.model->modes(); ++i)
        if (!std::isfinite(a_[static_cast<std::size_t>(el.offset + i)])) {
          failure_ = "non-finite acceleration of " + el.name + " mode " + std::to_string(i + 1) +
                     " at t = " + std::to_string(t_) + " s";
          return false;
        }
    failure_ = "non-finite camshaft acceleration at t = " + std::to_string(t_) + " s";
    return false;
  }
  // A step that is unstable grows without bound long before it overflows: a contact force no
  // pushrod valve train carries (100 kN, some 80 times this engine's peak), whether from that or
  // from an input far beyond the engine's range, is reported as a failure rather than written
  // out as a result.
  constexpr double kUnphysicalForce_N = 1e5;
  for (const auto& el : elements_)
    for (int j = 0; j < 3; ++j)
      if (std::abs(el.forces.contact_N[j]) > kUnphysicalForce_N) {
        failure_ = "the real-time model left the range of a valve train: " + el.name + " " + kContact[j] +
                   " force " + std::to_string(el.forces.contact_N[j]) + " N at t = " + std::to_string(t_) +
                   " s, over 100 kN (unstable, or an input far outside the engine's: its speed, its "
                   "configuration; cut-off " + std::to_string(static_cast<int>(options_.cutoff_hz)) +
                   " Hz, measured stable on the default engine from 1.05 to 8 kHz at 700-1100 r/min: README, \"Two models\")";
        return false;
      }
  // A contact between steel parts compresses by microns (7 um at this engine's peak cam force):
  // a millimetre is an interpenetration, from a contact stiffness, a lash or a lift table far
  // off, reported rather than integrated on.
  constexpr double kInterpenetration_m = 1e-3;
  for (const auto& el : elements_)
    for (int j = 0; j < 3; ++j)
      if (el.forces.compression_m[j] > kInterpenetration_m && el.forces.contact_N[j] > 0.0) {
        char msg[320];
        std::snprintf(msg, sizeof msg,
                      "the %s contact of %s interpenetrates by %.3g mm at t = %.6f s (steel contacts "
                      "compress by microns: check its stiffness, the lash and the lift table)",
                      kContact[j], el.name.c_str(), el.forces.compression_m[j] * 1e3, t_);
        failure_ = msg;
        return false;
      }
  // Valves lift by around a centimetre (10.7 mm here): a contact open by five times that is a
  // valve train flying apart (at nine times this engine's rated speed the valve floated 83 mm
  // with every force below 100 kN), reported rather than written out as a result.
  constexpr double kApart_m = 50e-3;
  for (const auto& el : elements_)
    for (int j = 0; j < 3; ++j)
      if (el.forces.compression_m[j] < -kApart_m) {
        char msg[360];
        std::snprintf(msg, sizeof msg,
                      "the real-time model left the range of a valve train: %s %s contact open by %.0f mm at "
                      "t = %.6f s, five times a valve's lift (the parts flying apart: an input far outside the "
                      "engine's, such as its speed)",
                      el.name.c_str(), kContact[j], -el.forces.compression_m[j] * 1e3, t_);
        failure_ = msg;
        return false;
      }
  return true;
}

bool RealtimeModel::advance_to(double t) {
  const double span = t - t_;
  if (span <= 0.0) return true;
  const long n = std::max(1L, static_cast<long>(std::ceil(span / step_ - 1e-9)));
  const double h = span / static_cast<double>(n);
  const bool watch = options_.opening_window_s > 0.0;
  for (long i = 0; i < n; ++i) {
    if (watch && t_ < fine_until_t_) {  // within a window after an opening: half steps
      if (!step(0.5 * h) || !step(0.5 * h)) return false;
      continue;
    }
    // The whole state is saved only where a valve may open within the step (copying it every
    // step was 5 % of a run's instructions); the contact states that tell an opening always.
    const bool saved = watch && valve_may_open(h);
    if (saved) save_step_start();
    if (watch) watch_contacts();
    if (!step(h)) return false;
    if (watch && valve_opened_since_step_start()) {  // taken again in halves, the window opens
      if (saved) {
        restore_step_start();
        fine_until_t_ = t_ + options_.opening_window_s;
        if (!step(0.5 * h) || !step(0.5 * h)) return false;
      } else {  // not foreseen: the window opens from here
        ++unforeseen_openings_;
        fine_until_t_ = t_ + options_.opening_window_s;
      }
    }
  }
  t_ = t;  // no drift of the sample grid
  return true;
}

VT_CLONES void RealtimeModel::save_step_start() {
  StepStart& s = *step_start_;
  s.x = x_;
  s.v = v_;
  s.a = a_;
  const auto shaft = static_cast<std::ptrdiff_t>(shaft_->y.offset);  // the elements' entries are not read
  std::copy(shaft_accel_.begin() + shaft, shaft_accel_.end(), s.shaft_accel.begin() + shaft);
  s.loads = shaft_->loads;
  s.landings = landings_;
  for (std::size_t i = 0; i < elements_.size(); ++i) {
    s.elements[i] = elements_[i];
    if (elements_[i].landing) s.landing[i] = elements_[i].landing_state;
  }
  s.t = t_;
}

bool RealtimeModel::valve_may_open(double h) const {
  const double reach = kOpeningLookahead * h;
  for (const auto& el : elements_) {
    if (el.landing) continue;
    const ReducedElement::Forces& f = el.forces;
    // The seat's compression, or the lash's gap, closing to zero within the reach at its rate;
    // a seated valve whose rocker presses on it (the lash closed) is about to lift.
    if (el.base != Element::kOpen &&
        (f.contact_N[1] > 0.0 || f.compression_m[2] + std::min(f.compression_rate_m_s[2], 0.0) * reach <= 0.0))
      return true;
    if (!(f.contact_N[1] > 0.0) && f.compression_m[1] + std::max(f.compression_rate_m_s[1], 0.0) * reach > 0.0)
      return true;
  }
  return false;
}

void RealtimeModel::watch_contacts() {
  for (std::size_t i = 0; i < elements_.size(); ++i) {
    const Element& el = elements_[i];
    step_start_->watched[i] = {el.base, el.landing, el.forces.contact_N[1]};
  }
}

bool RealtimeModel::valve_opened_since_step_start() const {
  for (std::size_t i = 0; i < elements_.size(); ++i) {
    const StepStart::Watched& before = step_start_->watched[i];
    const Element& now = elements_[i];
    if (before.landing || now.landing) continue;  // a landing is sub-stepped already
    if (before.base != Element::kOpen && now.base == Element::kOpen) return true;  // the valve left its seat
    if (!(before.lash_N > 0.0) && now.forces.contact_N[1] > 0.0) return true;  // the rocker met the valve
  }
  return false;
}

void RealtimeModel::restore_step_start() {
  const StepStart& s = *step_start_;
  x_ = s.x;
  v_ = s.v;
  a_ = s.a;
  const auto shaft = static_cast<std::ptrdiff_t>(shaft_->y.offset);
  std::copy(s.shaft_accel.begin() + shaft, s.shaft_accel.end(), shaft_accel_.begin() + shaft);
  shaft_->loads = s.loads;
  landings_ = s.landings;
  for (std::size_t i = 0; i < elements_.size(); ++i) {
    Element& el = elements_[i];
    const bool rebase = el.base != s.elements[i].base;
    static_cast<ElementMotion&>(el) = s.elements[i];
    if (el.landing) el.landing_state = s.landing[i];
    if (rebase) load_base(el);
  }
  t_ = s.t;
}

double RealtimeModel::static_state(double t, std::vector<double>& x) {
  // Alternating solution: each element's equilibrium on the current shaft, then the shaft's
  // static response to the elements' forces, until the shaft stops moving.
  Shaft& s = *shaft_;
  std::vector<double> zero(static_cast<std::size_t>(n_), 0.0), acc(static_cast<std::size_t>(n_));
  double change = 0.0;
  for (int it = 0; it < 100; ++it) {
    evaluate(t, x.data(), zero.data(), acc.data());  // shaft at the cams, lifts, forces
    for (auto& el : elements_) {
      // In the base of the seat's state at the equilibrium (set_base works on x_: x here is
      // the caller's, so the base is only chosen, the state written below).
      for (int pass = 0; pass < 2; ++pass) {
        const Eigen::VectorXd eta = el.model->equilibrium(el.u);
        std::fill(x.begin() + el.offset, x.begin() + el.offset + el.slots, 0.0);
        std::copy(eta.data(), eta.data() + eta.size(), x.begin() + el.offset);
        std::vector<double> a(static_cast<std::size_t>(el.model->modes()));
        el.forces = el.model->evaluate(eta.data(), zero.data(), el.u, 0.0, 0.0, a.data(), ReducedElement::Forces(), 1e-10);
        const int wanted = seat_base(el);
        if (wanted == el.base) break;
        el.base = wanted;
        el.model = el.bases[wanted].get();
        load_base(el);
      }
    }
    evaluate(t, x.data(), zero.data(), acc.data());
    change = 0.0;
    for (ShaftPart* p : {&s.y, &s.z, &s.torsion})
      for (int i = 0; i < p->modes; ++i) {
        const double dx = acc[static_cast<std::size_t>(p->offset + i)] / p->omega2[i];
        x[static_cast<std::size_t>(p->offset + i)] += static_relaxation_ * dx;
        change = std::max(change, std::abs(dx));
      }
    if (change < 1e-15) break;
  }
  return change;
}

void RealtimeModel::reset(double t0) {
  quasi_static_ = true;
  for (auto& el : elements_) el.landing = false;
  std::fill(shaft_accel_.begin(), shaft_accel_.end(), 0.0);
  std::vector<double> x0;
  const auto solve_from_rest = [&] {
    for (auto& el : elements_) el.forces = ReducedElement::Forces();
    shaft_->loads.setZero();
    x0.assign(static_cast<std::size_t>(n_), 0.0);
    return static_state(t0, x0);
  };
  // Measured: 2 to 6 kHz settle to 1e-15 within 40-150 iterations of full corrections; at
  // 8 kHz with eight elements they settle into a two-cycle (the shaft moving 7e-8 back and
  // forth), which half corrections damp (settled within 60). Where neither settles, a start
  // from it would blow up in the first step: refused, naming why.
  static_relaxation_ = 1.0;
  if (double change = solve_from_rest(); !(change < 1e-9)) {
    static_relaxation_ = 0.5;
    change = solve_from_rest();
    if (!(change < 1e-9)) {
      char msg[320];
      std::snprintf(msg, sizeof msg,
                    "the real-time model's quasi-static start does not converge at a %.0f Hz cut-off with %zu "
                    "element(s) (the shaft/element alternation, full and half corrections, still moves %.3g after "
                    "100 iterations); measured to start at 1.05-8 kHz on the default engine (README, \"Two models\")",
                    options_.cutoff_hz, elements_.size(), change);
      throw std::runtime_error(msg);
    }
  }
  std::vector<double> x1 = x0;
  const double dt = 1e-7;
  static_state(t0 + dt, x1);
  quasi_static_ = false;
  x_ = x0;
  for (int i = 0; i < n_; ++i) v_[static_cast<std::size_t>(i)] = (x1[static_cast<std::size_t>(i)] - x0[static_cast<std::size_t>(i)]) / dt;
  t_ = t0;
  // Films at their steady value, then the state's accelerations.
  static_state(t0, x0);
  for (auto& el : elements_) el.film = std::max(el.lub.film_dh_m, 1e-9);
  evaluate(t0, x_.data(), v_.data(), a_.data(), true);
  if (options_.shaft_inertia_at_cams) store_shaft_accelerations(v_.data());
  steps_ = 0;
  unforeseen_openings_ = landings_ = 0;
  evaluations_ = 0;
  failure_.clear();
  last_output_t_ = NAN;
  last_step_ = 0.0;  // no step either side of the first sample yet
  fine_until_t_ = -INFINITY;  // a window after an opening ends with the run it opened in
  for (auto& el : elements_) {
    el.seat_impulse_m_s = 0.0;
    el.valve_back_half_m_s = NAN;
  }
}

VT_CLONES void RealtimeModel::output(Sample& out) {
  Shaft& s = *shaft_;  // work space only
  const DriveState drive = speed_.at(t_);
  out.time_s = t_;
  out.cam_angle_rad = wrap_angle(drive.angle_rad);
  out.cam_speed_rad_s = drive.speed_rad_s;
  // Shaft at every node: retained modes plus the dropped modes' response to this evaluation's
  // cam forces.
  const int nodes = s.nodes;
  out.node_deflection_y_m.resize(static_cast<std::size_t>(nodes));
  out.node_deflection_z_m.resize(static_cast<std::size_t>(nodes));
  out.node_angular_deviation_rad.resize(static_cast<std::size_t>(nodes));
  // [modal coordinates; cam loads] of a part, then its nodes' and cams' outputs in one product each.
  const bool nodes_wanted = out.want_shaft_nodes || !prescribed_drive_;  // a compliant drive's torque reads node 0
  const auto& always = out.element_details_always;
  const auto element_details = [&](std::size_t i) { return out.want_element_details || (i < always.size() && always[i]); };
  bool details = out.want_element_details;  // the shaft at the cams: for any element that wants its details
  for (std::size_t i = 0; i < always.size() && !details; ++i) details = always[i];
  const int nc = static_cast<int>(elements_.size());  // the slopes follow the deflections in cy, cz
  const auto part_outputs = [&](const ShaftPart& p, const double* load, double* at_nodes, double* at_cams) {
    if (!nodes_wanted && !details) return;
    std::copy(x_.data() + p.offset, x_.data() + p.offset + p.modes, s.output_in.data());
    std::copy(load, load + nc, s.output_in.data() + p.modes);
    if (nodes_wanted) mv(p.nodes_out, s.output_in.data(), at_nodes);
    if (details) mv(p.cams_out, s.output_in.data(), at_cams);
  };
  part_outputs(s.y, s.loads.data(), out.node_deflection_y_m.data(), s.cy.data());
  part_outputs(s.z, s.loads.data() + nc, out.node_deflection_z_m.data(), s.cz.data());
  part_outputs(s.torsion, s.loads.data() + 2 * nc, out.node_angular_deviation_rad.data(), s.cphi.data());
  const double* xt = x_.data() + s.torsion.offset;
  const double* vt = v_.data() + s.torsion.offset;
  if (prescribed_drive_) {
    out.drive_torque_Nm = s.torsion_mass[0] * drive.accel_rad_s2 +
                          s.drive_torque_on_x.dot(Eigen::Map<const Eigen::RowVectorXd>(xt, s.torsion.modes)) +
                          s.drive_torque_on_v.dot(Eigen::Map<const Eigen::RowVectorXd>(vt, s.torsion.modes)) +
                          s.drive_torque_on_torque.dot(s.loads.tail(nc).transpose());
  } else {
    const double rate0 = s.torsion.at_nodes.row(0).dot(Eigen::Map<const Eigen::RowVectorXd>(vt, s.torsion.modes));
    out.drive_torque_Nm = -drive_.stiffness_Nm_rad * out.node_angular_deviation_rad[0] - drive_.damping_Nms_rad * rate0;
  }
  const Eigen::VectorXd &cy = s.cy, &cz = s.cz, &cphi = s.cphi;
  out.elements.resize(elements_.size());
  for (std::size_t i = 0; i < elements_.size(); ++i) {
    Element& el = elements_[i];
    ElementSample& o = out.elements[i];
    const ReducedElement& m = *el.model;
    const double* eta = x_.data() + el.offset;
    const double* eta_dot = v_.data() + el.offset;
    o.lift_kin_m = el.cam_lift_m;
    o.normal_force_N = el.forces.contact_N[0];
    o.friction_force_N = el.lub.friction_force;
    o.cam_torque_Nm = el.lub.cam_torque;
    o.film_thickness_m = o.normal_force_N > kFilmReportLoadFloor_N ? el.film : NAN;
    o.entraining_velocity_m_s = el.lub.entraining_velocity_m_s;
    o.contact_offset_m = el.lub.contact_offset_m;
    o.seat_force_N = el.forces.contact_N[2];
    // The seat's impacts since the last output as the mean acceleration over that interval
    // (what an accelerometer sampled with a boxcar average reads; below the cut-off the
    // impact is short enough for its length not to matter).
    const double interval = std::isfinite(last_output_t_) && t_ > last_output_t_ ? t_ - last_output_t_ : step_;
    // The valve's mean acceleration over the step either side of the sample (centred_valve_accel):
    // point samples of the landing base caught or missed its 30-50 us seat pulses.
    // (Most samples: no switch at the step's end, no landing: the point acceleration is the
    // centred mean.)
    o.valve_accel_mps2 = (el.landing || !std::isnan(el.valve_back_half_m_s) ? centred_valve_accel(el)
                                                                              : valve_point_accel(el)) +
                         el.seat_impulse_m_s / interval;
    el.seat_impulse_m_s = 0.0;
    if (!element_details(i)) continue;
    double probe[Element::kProbes];
    if (el.landing)
      el.lander->model().measure(el.landing_probes, el.landing_state.eta.data(), el.landing_state.eta_dot.data(), el.u,
                                 el.u_dot, el.u_ddot, el.forces, probe);
    else
      m.measure(el.probes[el.base], eta, eta_dot, el.u, el.u_dot, el.u_ddot, el.forces, probe);
    o.tappet_disp_m = probe[Element::kTappetDisp];
    o.pushrod_force_N = probe[Element::kPushrodForce];
    o.spring_force_N = el.spring_preload_N + probe[Element::kSpringForce];
    o.valve_disp_m = probe[Element::kValveDisp];
    o.valve_vel_m_s = probe[Element::kValveVel];
    o.deflection_normal_m = el.cos_a * cy[el.cam] + el.sin_a * cz[el.cam];
    o.deflection_tangential_m = -el.sin_a * cy[el.cam] + el.cos_a * cz[el.cam];
    o.angular_deviation_rad = cphi[el.cam];
    o.bending_slope_rad = el.cos_a * cy[nc + el.cam] + el.sin_a * cz[nc + el.cam];
  }
  last_output_t_ = t_;
}

std::vector<double> RealtimeModel::linearised_frequencies_hz() {
  // Every valve open (lift at the lobe centre, where the contact offset vanishes, as the
  // reference's modal analysis assumes), input at rest, no friction; the Jacobian of the
  // accelerations by central differences. The modal coordinates have unit mass, so the
  // eigenvalues of -A are w^2 (A is not exactly symmetric: the lagged shaft coupling).
  const std::vector<double> x_saved = x_, v_saved = v_, a_saved = a_, shaft_accel_saved = shaft_accel_;
  const double t_saved = t_;
  std::fill(shaft_accel_.begin(), shaft_accel_.end(), 0.0);
  std::vector<int> bases_saved;
  for (const auto& el : elements_) bases_saved.push_back(el.base);
  linearising_ = quasi_static_ = true;
  std::vector<double> x(static_cast<std::size_t>(n_), 0.0), zero(x.size(), 0.0), ap(x.size()), am(x.size());
  static_state(t_, x);
  const Eigen::VectorXd loads = shaft_->loads;
  std::vector<ReducedElement::Forces> warm;
  for (const auto& el : elements_) warm.push_back(el.forces);
  auto accelerations = [&](std::vector<double>& xs, std::vector<double>& out) {
    shaft_->loads = loads;
    for (std::size_t i = 0; i < elements_.size(); ++i) elements_[i].forces = warm[i];
    evaluate(t_, xs.data(), zero.data(), out.data());
  };
  Eigen::MatrixXd jac(n_, n_);
  for (int c = 0; c < n_; ++c) {
    const double h = 1e-6 * std::max(1e-3, std::abs(x[static_cast<std::size_t>(c)]));
    std::vector<double> xp = x, xm = x;
    xp[static_cast<std::size_t>(c)] += h;
    xm[static_cast<std::size_t>(c)] -= h;
    accelerations(xp, ap);
    accelerations(xm, am);
    for (int r = 0; r < n_; ++r) jac(r, c) = (ap[static_cast<std::size_t>(r)] - am[static_cast<std::size_t>(r)]) / (2 * h);
  }
  // The inertia the elements' dropped modes add to the shaft at the cams (the input's
  // acceleration, which the step takes from the previous step): a = A x + G a, so the modes
  // are those of (I - G)^-1 A.
  Eigen::MatrixXd added = Eigen::MatrixXd::Zero(n_, n_);
  if (options_.shaft_inertia_at_cams) {
    accelerations(x, am);
    for (int c = shaft_->y.offset; c < n_; ++c) {
      const double h = 1.0;  // m/s^2 (linear in it)
      shaft_accel_[static_cast<std::size_t>(c)] = h;
      accelerations(x, ap);
      shaft_accel_[static_cast<std::size_t>(c)] = 0.0;
      for (int r = 0; r < n_; ++r) added(r, c) = (ap[static_cast<std::size_t>(r)] - am[static_cast<std::size_t>(r)]) / h;
    }
  }
  linearising_ = quasi_static_ = false;
  const Eigen::MatrixXd mass = Eigen::MatrixXd::Identity(n_, n_) - added;
  const Eigen::VectorXcd ev = Eigen::EigenSolver<Eigen::MatrixXd>(mass.partialPivLu().solve(-jac), false).eigenvalues();
  std::vector<double> hz;
  for (int i = 0; i < ev.size(); ++i) hz.push_back(std::sqrt(std::max(0.0, ev[i].real())) / (2 * M_PI));
  std::sort(hz.begin(), hz.end());
  // Back to where the run was.
  for (std::size_t i = 0; i < elements_.size(); ++i) {
    Element& el = elements_[i];
    el.base = bases_saved[i];
    el.model = el.bases[el.base].get();
    load_base(el);
  }
  x_ = x_saved;
  v_ = v_saved;
  t_ = t_saved;
  shaft_accel_ = shaft_accel_saved;
  evaluate(t_, x_.data(), v_.data(), a_.data(), true);
  a_ = a_saved;
  return hz;
}

}  // namespace valvetrain_hil::model
