#include "valvetrain_hil/model/reference_model.h"

#include "valvetrain_hil/model/cam_tappet_parameters.h"
#include "valvetrain_hil/model/ehl_line_contact.h"
#include "valvetrain_hil/model/lubricant.h"
#include "valvetrain_hil/model/phasing.h"

#include <Eigen/SparseLU>
#include <unsupported/Eigen/AutoDiff>

#include <algorithm>
#include <cmath>
#include <map>
#include <set>
#include <stdexcept>

namespace valvetrain_hil::model {

namespace {
using Ad = Eigen::AutoDiffScalar<Eigen::Matrix<double, 7, 1>>;
enum LocalVar { kPhi = 0, kPhiRate, kWn, kWnRate, kXt, kXtRate, kFilm };

/// Elastic energy stored in a smooth contact at compression d (integral of the law's elastic part).
double contact_energy(const ContactLaw& law, double d) {
  const double w = law.width_m, k = law.stiffness_N_m;
  if (d <= -w) return 0.0;
  if (d < w) return k * std::pow(d + w, 3) / (12.0 * w);
  return 0.5 * k * d * d + k * w * w / 6.0;
}
}  // namespace

struct ReferenceModel::Element {
  std::string name;
  int offset = 0;  // q index of the element's DOF 0
  int node = 0;
  double cos_a = 1.0, sin_a = 0.0;
  int tors = -1;  // q index of the cam node's torsion DOF, -1 if prescribed
  const CamProfile* profile = nullptr;
  double lobe_centre_rad = 0.0;
  double base_circle_radius_m = 0.0;
  CamTappetParameters cam;
  struct Contact {
    ContactLaw law;
    double gap = 0.0;
    std::vector<std::pair<int, double>> a;  // q-space coefficients
  };
  std::vector<Contact> chain;  // tappet-pushrod, pushrod-rocker, rocker-valve, valve seat
  const ValveTrainElement* model = nullptr;
  ValveTrainParameters params;
};

struct ReferenceModel::JacobianSink {
  std::vector<std::pair<int, int>>* pattern = nullptr;
  Eigen::SparseMatrix<double>* values = nullptr;
  const Eigen::VectorXd* mass = nullptr;
  int nq = 0;
  void add(int row, int col, double v) {
    if (pattern)
      pattern->push_back({row, col});
    else
      values->coeffRef(row, col) += v;
  }
  /// d(force_i)/d(y_col): goes to the velocity row of DOF i, divided by its mass.
  void force(int i, int col, double v) { add(nq + i, col, pattern ? 0.0 : v / (*mass)[i]); }
};

ReferenceModel::ReferenceModel(const EngineParameters& e, const std::vector<std::string>& active,
                               SpeedProfile speed, Options options)
    : structure_(e, active, MassMatrix::Lumped), speed_(std::move(speed)), drive_(e.camshaft.drive),
      options_(options) {
  if (e.camshaft.journals.empty())
    throw std::invalid_argument("the camshaft has no journals: the reference model needs them to "
                                "hold the shaft in bending (camshaft.journals)");
  const CamshaftFe& fe = structure_.shaft();
  nodes_ = fe.node_count();
  prescribed_drive_ = drive_.type == DriveType::PrescribedSpeed;
  nt_ = prescribed_drive_ ? nodes_ - 1 : nodes_;
  const int ns = structure_.dof_count();  // bending + elements
  nq_ = ns + nt_;
  ne_ = static_cast<int>(structure_.elements().size());

  // Linear structure in q space: bending + elements from EngineStructure (no unilateral
  // contact), torsion from the FE shaft.
  const Eigen::MatrixXd ks = structure_.stiffness({}), cs = structure_.damping({});
  std::vector<Eigen::Triplet<double>> kt, ct;
  for (int r = 0; r < ns; ++r)
    for (int c = 0; c < ns; ++c) {
      if (ks(r, c) != 0.0) kt.emplace_back(q_of_structure_dof(r), q_of_structure_dof(c), ks(r, c));
      if (cs(r, c) != 0.0) ct.emplace_back(q_of_structure_dof(r), q_of_structure_dof(c), cs(r, c));
    }
  const Eigen::MatrixXd tk = fe.torsion_stiffness(), tc = fe.torsion_damping();
  for (int r = 0; r < nodes_; ++r)
    for (int c = 0; c < nodes_; ++c) {
      const int qr = torsion_index(r), qc = torsion_index(c);
      if (qr < 0 || qc < 0) continue;
      if (tk(r, c) != 0.0) kt.emplace_back(qr, qc, tk(r, c));
      if (tc(r, c) != 0.0) ct.emplace_back(qr, qc, tc(r, c));
    }
  if (!prescribed_drive_) {
    kt.emplace_back(torsion_index(0), torsion_index(0), drive_.stiffness_Nm_rad);
    ct.emplace_back(torsion_index(0), torsion_index(0), drive_.damping_Nms_rad);
  }
  k_.resize(nq_, nq_);
  c_.resize(nq_, nq_);
  k_.setFromTriplets(kt.begin(), kt.end());
  c_.setFromTriplets(ct.begin(), ct.end());
  torsion_k_row0_ = tk.row(0);
  torsion_c_row0_ = tc.row(0);

  mass_ = Eigen::VectorXd::Zero(nq_);
  for (int d = 0; d < ns; ++d) mass_[q_of_structure_dof(d)] = structure_.mass()(d, d);
  torsion_mass_ = fe.torsion_mass().diagonal();
  if (!prescribed_drive_) torsion_mass_[0] += drive_.inertia_kg_m2;
  for (int n = 0; n < nodes_; ++n)
    if (torsion_index(n) >= 0) mass_[torsion_index(n)] = torsion_mass_[n];

  // Cam profiles and contact parameters shared by the elements.
  std::map<std::string, int> profile_index;
  profiles_.reserve(e.profiles.size());
  for (const auto& [name, table] : e.profiles) {
    profile_index[name] = static_cast<int>(profiles_.size());
    profiles_.emplace_back(table);
  }

  constant_force_ = Eigen::VectorXd::Zero(nq_);
  elements_.resize(static_cast<std::size_t>(ne_));
  for (int i = 0; i < ne_; ++i) {
    const auto& se = structure_.elements()[static_cast<std::size_t>(i)];
    const CamParameters& cam = e.cams[static_cast<std::size_t>(se.cam_index)];
    Element& el = elements_[static_cast<std::size_t>(i)];
    el.name = se.name;
    el.offset = q_of_structure_dof(se.offset);
    el.node = se.shaft_node;
    el.cos_a = std::cos(se.tappet_axis_angle_rad);
    el.sin_a = std::sin(se.tappet_axis_angle_rad);
    el.tors = torsion_index(se.shaft_node);
    el.profile = &profiles_[static_cast<std::size_t>(profile_index.at(cam.profile))];
    el.lobe_centre_rad = cam.lobe_centre_cam_angle_rad;
    el.base_circle_radius_m = cam.base_circle_radius_m;
    el.model = &se.model;
    el.params = se.model.parameters();
    const auto& conns = se.model.connections();
    const double f0 = el.params.spring.preload_N, ratio = el.params.rocker.ratio;
    const auto& ct_conn = conns[ValveTrainElement::kCamTappet];
    el.cam = cam_tappet_parameters(e, cam, ContactLaw::make(ct_conn.stiffness, ct_conn.damping, f0 * ratio,
                                                            options_.contact_width_fraction));
    const std::pair<int, double> refs[] = {{ValveTrainElement::kTappetPushrod, f0 * ratio},
                                           {ValveTrainElement::kPushrodRocker, f0 * ratio},
                                           {ValveTrainElement::kRockerValve, f0},
                                           {ValveTrainElement::kValveSeat, f0}};
    for (const auto& [ci, ref] : refs) {
      const auto& c = conns[static_cast<std::size_t>(ci)];
      Element::Contact k;
      k.law = ContactLaw::make(c.stiffness, c.damping, ref, options_.contact_width_fraction);
      k.gap = c.gap;
      for (const auto& [j, aj] : c.a) k.a.push_back({el.offset + j, aj});
      el.chain.push_back(k);
    }
    constant_force_[el.offset + ValveTrainElement::kValveUpper] -= f0;
    constant_force_[el.offset + ValveTrainElement::kRockerAngle] -=
        el.params.rocker.return_preload_N * el.params.rocker.pushrod_arm_m;
    layout_.element_names.push_back(el.name);
  }
  layout_.model_name = "reference";
  layout_.model_description =
      "reference: flexible camshaft (FE bending in two planes and torsion), lumped valve "
      "trains with unilateral contacts and a distributed spring, EHL cam-tappet contact with "
      "squeeze film and Greenwood-Tripp friction";
  layout_.node_positions_m = fe.node_positions_m();

  // Jacobian pattern: one pass of the evaluator in pattern mode.
  std::vector<std::pair<int, int>> entries;
  for (int i = 0; i < nq_; ++i) entries.push_back({i, nq_ + i});
  // Every diagonal entry is in the pattern (zero where f_i does not depend on y_i): CVODE forms
  // I - gamma J in place, and SUNMatScaleAddI_Sparse rebuilds the whole matrix when a diagonal
  // entry is missing (measured: 80 % of the run time).
  for (int i = 0; i < size(); ++i) entries.push_back({i, i});
  JacobianSink sink;
  sink.pattern = &entries;
  sink.nq = nq_;
  std::vector<double> y(static_cast<std::size_t>(size()), 0.0), f(static_cast<std::size_t>(nq_)),
      h(static_cast<std::size_t>(ne_));
  for (int i = 0; i < ne_; ++i) y[static_cast<std::size_t>(2 * nq_ + i)] = 1e-6;
  forces(0.0, y.data(), f.data(), h.data(), &sink);
  std::vector<Eigen::Triplet<double>> pt;
  for (const auto& [r, c] : entries) pt.emplace_back(r, c, 0.0);
  jac_pattern_.resize(size(), size());
  jac_pattern_.setFromTriplets(pt.begin(), pt.end());
  jac_pattern_.makeCompressed();
  col_starts_.assign(jac_pattern_.outerIndexPtr(), jac_pattern_.outerIndexPtr() + size() + 1);
  row_indices_.assign(jac_pattern_.innerIndexPtr(), jac_pattern_.innerIndexPtr() + jac_pattern_.nonZeros());
}

ReferenceModel::~ReferenceModel() = default;

int ReferenceModel::torsion_index(int node) const {
  const int base = 4 * nodes_;
  if (prescribed_drive_) return node == 0 ? -1 : base + node - 1;
  return base + node;
}

void ReferenceModel::forces(double t, const double* y, double* f, double* film_rate,
                            JacobianSink* jac) const {
  const double* q = y;
  const double* v = y + nq_;
  const double* film = y + 2 * nq_;
  Eigen::Map<const Eigen::VectorXd> qv(q, nq_), vv(v, nq_);
  Eigen::Map<Eigen::VectorXd> fv(f, nq_);
  fv = constant_force_ - k_ * qv - c_ * vv;
  if (jac) {
    for (int col = 0; col < nq_; ++col) {
      for (Eigen::SparseMatrix<double>::InnerIterator it(k_, col); it; ++it)
        jac->force(static_cast<int>(it.row()), col, -it.value());
      for (Eigen::SparseMatrix<double>::InnerIterator it(c_, col); it; ++it)
        jac->force(static_cast<int>(it.row()), nq_ + col, -it.value());
    }
  }
  const DriveState drive = speed_.at(t);
  // Rigid-body acceleration of the input: every torsion DOF is a deviation from it.
  for (int n = 0; n < nodes_; ++n)
    if (torsion_index(n) >= 0) f[torsion_index(n)] -= torsion_mass_[n] * drive.accel_rad_s2;

  for (int i = 0; i < ne_; ++i) {
    const Element& el = elements_[static_cast<std::size_t>(i)];
    for (const auto& c : el.chain) {
      double d = -c.gap, dr = 0.0;
      for (const auto& [j, aj] : c.a) {
        d += aj * q[j];
        dr += aj * v[j];
      }
      const ContactForce cf = evaluate(c.law, d, dr);
      for (const auto& [j, aj] : c.a) f[j] -= aj * cf.force_N;
      if (jac)
        for (const auto& [j, aj] : c.a)
          for (const auto& [k, ak] : c.a) {
            jac->force(j, k, -aj * ak * cf.d_force_d_compression);
            jac->force(j, nq_ + k, -aj * ak * cf.d_force_d_rate);
          }
    }
    // Cam-tappet contact at the local cam angle.
    const CamContactState st = cam_state(el, drive.angle_rad, y);
    const int yq = st.yq, zq = st.zq, xt = st.xt;
    const CamLift& lift = st.lift;
    const double phi_rate = st.phi_rate, wn = st.wn, wn_rate = st.wn_rate;
    const int fi = 2 * nq_ + i;
    double fn, ff, torque;
    if (!jac) {
      const auto r = cam_contact(el, st, y, film[i], drive.speed_rad_s);
      fn = r.normal_force;
      ff = r.friction_force;
      torque = r.cam_torque;
      film_rate[i] = r.film_rate;
    } else {
      auto var = [](double value, int k) { return Ad(value, 7, k); };
      const auto r = cam_tappet_contact<Ad>(el.cam, lift, var(0.0, kPhi), var(phi_rate, kPhiRate),
                                            var(wn, kWn), var(wn_rate, kWnRate), var(q[xt], kXt),
                                            var(v[xt], kXtRate), var(film[i], kFilm),
                                            drive.speed_rad_s, quasi_static_ ? 0.0 : 1.0);
      fn = r.normal_force.value();
      ff = r.friction_force.value();
      torque = r.cam_torque.value();
      film_rate[i] = r.film_rate.value();
      // Local variable k -> global state columns with weights.
      // Local variable k -> at most two global state columns with weights (no allocation:
      // this runs at every Jacobian evaluation).
      struct Columns {
        int n = 0;
        std::pair<int, double> c[2];
        const std::pair<int, double>* begin() const { return c; }
        const std::pair<int, double>* end() const { return c + n; }
      };
      const auto columns = [&](int k) {
        Columns out;
        auto add = [&](int col, double w) { out.c[out.n++] = {col, w}; };
        switch (k) {
          case kPhi: if (el.tors >= 0) add(el.tors, 1.0); break;
          case kPhiRate: if (el.tors >= 0) add(nq_ + el.tors, 1.0); break;
          case kWn: add(yq, el.cos_a); add(zq, el.sin_a); break;
          case kWnRate: add(nq_ + yq, el.cos_a); add(nq_ + zq, el.sin_a); break;
          case kXt: add(xt, 1.0); break;
          case kXtRate: add(nq_ + xt, 1.0); break;
          default: add(fi, 1.0); break;
        }
        return out;
      };
      const auto& dfn = r.normal_force.derivatives();
      const auto& dff = r.friction_force.derivatives();
      const auto& dt = r.cam_torque.derivatives();
      const auto& dh = r.film_rate.derivatives();
      for (int k = 0; k < 7; ++k)
        for (const auto& [col, w] : columns(k)) {
          jac->force(xt, col, w * dfn[k]);
          jac->force(yq, col, w * (-el.cos_a * dfn[k] + el.sin_a * dff[k]));
          jac->force(zq, col, w * (-el.sin_a * dfn[k] - el.cos_a * dff[k]));
          if (el.tors >= 0) jac->force(el.tors, col, -w * dt[k]);
          jac->add(fi, col, w * dh[k]);
        }
    }
    f[xt] += fn;
    // The contact pushes the shaft away from the tappet (-n); friction opposes the cam
    // surface's sliding along t = (-sin a, cos a).
    f[yq] += -el.cos_a * fn + el.sin_a * ff;
    f[zq] += -el.sin_a * fn - el.cos_a * ff;
    if (el.tors >= 0) f[el.tors] -= torque;
  }
}

bool ReferenceModel::rhs(double t, const double* y, double* ydot) {
  std::copy(y + nq_, y + 2 * nq_, ydot);
  forces(t, y, ydot + nq_, ydot + 2 * nq_, nullptr);
  for (int i = 0; i < nq_; ++i) ydot[nq_ + i] /= mass_[i];
  for (int i = 0; i < size(); ++i)
    if (!std::isfinite(ydot[i]) || !std::isfinite(y[i])) {
      const double angle = wrap_angle(speed_.at(t).angle_rad) * 180.0 / M_PI;
      failure_ = "non-finite " + std::string(std::isfinite(y[i]) ? "derivative of " : "") +
                 describe_state(i) + " at t = " + std::to_string(t) + " s, cam angle " +
                 std::to_string(angle) + " deg";
      return false;
    }
  return true;
}

bool ReferenceModel::jacobian(double t, const double* y, double* values) {
  // Work space sized once (set-up), reused at every call.
  Eigen::SparseMatrix<double>& j = jac_work_;
  if (j.nonZeros() != jac_pattern_.nonZeros()) j = jac_pattern_;
  std::fill(j.valuePtr(), j.valuePtr() + j.nonZeros(), 0.0);
  for (int i = 0; i < nq_; ++i) j.coeffRef(i, nq_ + i) = 1.0;
  JacobianSink sink;
  sink.values = &j;
  sink.mass = &mass_;
  sink.nq = nq_;
  force_work_.resize(static_cast<std::size_t>(nq_));
  film_work_.resize(static_cast<std::size_t>(ne_));
  forces(t, y, force_work_.data(), film_work_.data(), &sink);
  if (j.nonZeros() != jac_pattern_.nonZeros()) return false;  // pattern violated
  std::copy(j.valuePtr(), j.valuePtr() + j.nonZeros(), values);
  for (Eigen::Index k = 0; k < j.nonZeros(); ++k)
    if (!std::isfinite(values[k])) return false;
  return true;
}

ReferenceModel::CamContactState ReferenceModel::cam_state(const Element& el, double angle,
                                                          const double* y) const {
  const double* q = y;
  const double* v = y + nq_;
  CamContactState st;
  st.yq = 2 * el.node;
  st.zq = 2 * nodes_ + 2 * el.node;
  st.xt = el.offset + ValveTrainElement::kTappet;
  st.phi = el.tors >= 0 ? q[el.tors] : 0.0;
  st.phi_rate = el.tors >= 0 ? v[el.tors] : 0.0;
  st.lift = el.profile->at(angle + st.phi - el.lobe_centre_rad);
  if (lift_scale_ != 1.0) {  // only while the initial state is continued from zero lift
    st.lift.lift_m *= lift_scale_;
    st.lift.velocity_m_rad *= lift_scale_;
    st.lift.pseudo_accel_m_rad2 *= lift_scale_;
    st.lift.jerk_m_rad3 *= lift_scale_;
  }
  st.wn = el.cos_a * q[st.yq] + el.sin_a * q[st.zq];
  st.wn_rate = el.cos_a * v[st.yq] + el.sin_a * v[st.zq];
  st.wt = -el.sin_a * q[st.yq] + el.cos_a * q[st.zq];
  return st;
}

CamTappetResult<double> ReferenceModel::cam_contact(const Element& el, const CamContactState& st,
                                                    const double* y, double film, double omega) const {
  return cam_tappet_contact<double>(el.cam, st.lift, 0.0, st.phi_rate, st.wn, st.wn_rate, y[st.xt],
                                    y[nq_ + st.xt], film, omega, quasi_static_ ? 0.0 : 1.0);
}

void ReferenceModel::roots(double t, const double* y, double* g) const {
  const DriveState drive = speed_.at(t);
  for (int i = 0; i < ne_; ++i) {
    const CamContactState st = cam_state(elements_[static_cast<std::size_t>(i)], drive.angle_rad, y);
    g[i] = st.lift.lift_m + st.wn - y[st.xt];
  }
}

double ReferenceModel::max_step_s() const {
  double w_max = 0.0;
  for (const double t : speed_.breakpoints()) w_max = std::max(w_max, std::abs(speed_.at(t).speed_rad_s));
  if (!(w_max > 0.0)) return 0.0;
  double step = 2.0 * M_PI;
  for (const auto& p : profiles_) step = std::min(step, p.table_step_rad());
  return step / w_max;
}

std::vector<double> ReferenceModel::absolute_tolerances(double rtol) const {
  // Scales that make every translation's absolute tolerance 1e-3 m x rtol (1 nm at the
  // default rtol 1e-6, well below the micrometre deflections the outputs resolve): shaft and
  // element translations 1 mm, shaft slope 1e-2, torsion 1 mrad, rocker angle 10 mrad, film
  // 1 um; velocities: sizes times 2 pi x 1 kHz, the band the outputs resolve (keeps velocity
  // and position errors consistent). Measured: a 10 pm shaft tolerance made the solver take
  // 10x more steps for nothing the outputs show.
  std::vector<double> a(static_cast<std::size_t>(size()));
  const double w = 2.0 * M_PI * 1000.0;
  for (int i = 0; i < nq_; ++i) {
    double scale = 1e-3;
    if (i < 4 * nodes_) scale = (i % 2 == 0) ? 1e-3 : 1e-2;
    else if (i < 4 * nodes_ + nt_) scale = 1e-3;
    for (const auto& el : elements_)
      if (i == el.offset + ValveTrainElement::kRockerAngle) scale = 1e-2;
      else if (i == el.offset + ValveTrainElement::kRockerPivot) scale = 1e-4;
    a[static_cast<std::size_t>(i)] = rtol * scale;
    a[static_cast<std::size_t>(nq_ + i)] = rtol * scale * w;
  }
  for (int i = 0; i < ne_; ++i) a[static_cast<std::size_t>(2 * nq_ + i)] = rtol * 1e-6;
  return a;
}

std::vector<double> ReferenceModel::initial_state(double t0) const {
  // Newton on f(q, v = 0) = 0 with backtracking, the film held at its steady value, from the
  // previous solution: the cam lifts are raised from zero to their value in steps
  // (continuation), so every contact opens or closes gradually and Newton never starts far
  // from the answer.
  Eigen::SparseMatrix<double> j = jac_pattern_;
  std::vector<double> f(static_cast<std::size_t>(nq_)), h(static_cast<std::size_t>(ne_));
  auto residual = [&](double t, std::vector<double>& y, bool with_jacobian) {
    std::fill(y.begin() + nq_, y.begin() + 2 * nq_, 0.0);
    JacobianSink sink;
    sink.values = &j;
    sink.mass = &mass_;
    sink.nq = nq_;
    if (with_jacobian) std::fill(j.valuePtr(), j.valuePtr() + j.nonZeros(), 0.0);
    forces(t, y.data(), f.data(), h.data(), with_jacobian ? &sink : nullptr);
    return Eigen::Map<Eigen::VectorXd>(f.data(), nq_).norm();
  };
  const double force_scale = std::max(1.0, constant_force_.lpNorm<Eigen::Infinity>());
  auto solve = [&](double t, std::vector<double> y) {
    for (int it = 0; it < 200; ++it) {
      const std::vector<double> films = steady_films(t, y.data());
      std::copy(films.begin(), films.end(), y.begin() + 2 * nq_);
      const double r0 = residual(t, y, true);
      Eigen::SparseMatrix<double> jq = j.block(nq_, 0, nq_, nq_);
      jq = mass_.asDiagonal() * jq;
      Eigen::SparseLU<Eigen::SparseMatrix<double>> lu;
      lu.compute(jq);
      if (lu.info() != Eigen::Success)
        throw std::runtime_error("initial equilibrium: singular stiffness (a part of a valve "
                                 "train is held by nothing)");
      const Eigen::VectorXd dq = lu.solve(-Eigen::Map<Eigen::VectorXd>(f.data(), nq_));
      const std::vector<double> base = y;
      double step = 1.0, r1 = r0;
      for (int half = 0; half < 30; ++half, step *= 0.5) {
        for (int i = 0; i < nq_; ++i) y[static_cast<std::size_t>(i)] = base[static_cast<std::size_t>(i)] + step * dq[i];
        r1 = residual(t, y, false);
        if (r1 < r0 || step < 1e-6) break;
      }
      // Converged: a negligible step and a force balance to a micronewton per newton of preload.
      if (step * dq.lpNorm<Eigen::Infinity>() < 1e-13 && r1 < 1e-6 * force_scale) return y;
    }
    throw std::runtime_error("initial equilibrium did not converge at t = " + std::to_string(t) + " s");
  };
  std::vector<double> y(static_cast<std::size_t>(size()), 0.0);
  quasi_static_ = true;
  constexpr int kSteps = 20;
  std::vector<double> y0, y1;
  const double dt = 1e-7;
  try {
    for (int k = 0; k <= kSteps; ++k) {
      lift_scale_ = static_cast<double>(k) / kSteps;
      y = solve(t0, y);
    }
    y0 = y;
    y1 = solve(t0 + dt, y0);
  } catch (...) {
    lift_scale_ = 1.0;
    quasi_static_ = false;
    throw;
  }
  lift_scale_ = 1.0;
  quasi_static_ = false;
  std::vector<double> out = y0;
  for (int i = 0; i < nq_; ++i)
    out[static_cast<std::size_t>(nq_ + i)] = (y1[static_cast<std::size_t>(i)] - y0[static_cast<std::size_t>(i)]) / dt;
  return out;
}

void ReferenceModel::output(double t, const double* y, const double* ydot, Sample& out) const {
  const double* q = y;
  const double* v = y + nq_;
  const DriveState drive = speed_.at(t);
  out.time_s = t;
  out.cam_angle_rad = wrap_angle(drive.angle_rad);
  out.cam_speed_rad_s = drive.speed_rad_s;
  out.node_deflection_y_m.resize(static_cast<std::size_t>(nodes_));
  out.node_deflection_z_m.resize(static_cast<std::size_t>(nodes_));
  out.node_angular_deviation_rad.resize(static_cast<std::size_t>(nodes_));
  for (int n = 0; n < nodes_; ++n) {
    out.node_deflection_y_m[static_cast<std::size_t>(n)] = q[2 * n];
    out.node_deflection_z_m[static_cast<std::size_t>(n)] = q[2 * nodes_ + 2 * n];
    out.node_angular_deviation_rad[static_cast<std::size_t>(n)] =
        torsion_index(n) >= 0 ? q[torsion_index(n)] : 0.0;
  }
  // Drive torque: what the input end needs to follow the command.
  if (prescribed_drive_) {
    // Reaction of the input node: J0 alpha + sum_j (K_0j phi_j + C_0j phi'_j); a lagging shaft
    // (phi < 0) needs a positive torque.
    double torque = torsion_mass_[0] * drive.accel_rad_s2;
    for (int n = 1; n < nodes_; ++n)
      torque += torsion_k_row0_(0, n) * q[torsion_index(n)] + torsion_c_row0_(0, n) * v[torsion_index(n)];
    out.drive_torque_Nm = torque;
  } else {
    out.drive_torque_Nm = -drive_.stiffness_Nm_rad * q[torsion_index(0)] -
                          drive_.damping_Nms_rad * v[torsion_index(0)];
  }
  out.elements.resize(elements_.size());
  for (int i = 0; i < ne_; ++i) {
    const Element& el = elements_[static_cast<std::size_t>(i)];
    ElementSample& o = out.elements[static_cast<std::size_t>(i)];
    const CamContactState st = cam_state(el, drive.angle_rad, y);
    const int xt = st.xt;
    const auto r = cam_contact(el, st, y, y[2 * nq_ + i], drive.speed_rad_s);
    o.lift_kin_m = st.lift.lift_m;
    o.tappet_disp_m = q[xt];
    o.normal_force_N = r.normal_force;
    o.friction_force_N = r.friction_force;
    o.cam_torque_Nm = r.cam_torque;
    o.film_thickness_m = r.normal_force > kFilmReportLoadFloor_N ? y[2 * nq_ + i] : NAN;
    o.entraining_velocity_m_s = r.entraining_velocity_m_s;
    o.contact_offset_m = r.contact_offset_m;
    const auto& conns = el.model->connections();
    auto bilateral = [&](int ci) {
      const auto& c = conns[static_cast<std::size_t>(ci)];
      double d = 0, dr = 0;
      for (const auto& [j, aj] : c.a) {
        d += aj * q[el.offset + j];
        dr += aj * v[el.offset + j];
      }
      return c.stiffness * d + c.damping * dr;
    };
    o.pushrod_force_N = bilateral(ValveTrainElement::kPushrodSpring);
    const int last_seg = ValveTrainElement::kSpringSegments + el.params.spring.elements - 1;
    o.spring_force_N = el.params.spring.preload_N + bilateral(last_seg);
    {
      const auto& seat = el.chain[3];
      double d = -seat.gap, dr = 0;
      for (const auto& [j, aj] : seat.a) {
        d += aj * q[j];
        dr += aj * v[j];
      }
      o.seat_force_N = evaluate(seat.law, d, dr).force_N;
    }
    const int xv = el.offset + ValveTrainElement::kValveLower;
    o.valve_disp_m = q[xv];
    o.valve_vel_m_s = v[xv];
    o.valve_accel_mps2 = ydot[nq_ + xv];
    o.deflection_normal_m = st.wn;
    o.deflection_tangential_m = st.wt;
    o.angular_deviation_rad = st.phi;
    // The bending DOFs are (v, dv/dx) per node and plane (camshaft_fe.h): the slopes follow.
    o.bending_slope_rad = el.cos_a * q[st.yq + 1] + el.sin_a * q[st.zq + 1];
  }
}

std::string ReferenceModel::describe_state(int index) const {
  const char* kind = index < nq_ ? "position" : index < 2 * nq_ ? "velocity" : "film";
  if (index >= 2 * nq_) return elements_.at(static_cast<std::size_t>(index - 2 * nq_)).name + " film thickness";
  const int i = index % nq_;
  if (i < 2 * nodes_) return "shaft node " + std::to_string(i / 2) + " bending y " + kind;
  if (i < 4 * nodes_) return "shaft node " + std::to_string((i - 2 * nodes_) / 2) + " bending z " + kind;
  if (i < 4 * nodes_ + nt_)
    return "shaft node " + std::to_string(i - 4 * nodes_ + (prescribed_drive_ ? 1 : 0)) + " torsion " + kind;
  static const char* names[] = {"tappet", "pushrod lower end", "pushrod upper end", "rocker angle",
                                "rocker pivot", "valve upper mass", "valve lower mass"};
  for (const auto& el : elements_) {
    const int local = i - el.offset;
    if (local >= 0 && local < el.model->dof_count())
      return el.name + " " + (local < 7 ? names[local] : "spring node " + std::to_string(local - 6)) + " " + kind;
  }
  return "state " + std::to_string(index);
}

std::vector<double> ReferenceModel::steady_films(double t, const double* y) const {
  const DriveState drive = speed_.at(t);
  std::vector<double> out;
  for (int i = 0; i < ne_; ++i) {
    const Element& el = elements_[static_cast<std::size_t>(i)];
    out.push_back(cam_contact(el, cam_state(el, drive.angle_rad, y), y, y[2 * nq_ + i],
                              drive.speed_rad_s).film_dh_m);
  }
  return out;
}

double ReferenceModel::energy(double t, const double* y) const {
  const double* q = y;
  const double* v = y + nq_;
  Eigen::Map<const Eigen::VectorXd> qv(q, nq_), vv(v, nq_);
  double e = 0.5 * (vv.array().square() * mass_.array()).sum() + 0.5 * qv.dot(k_ * qv) -
             constant_force_.dot(qv);
  for (const auto& el : elements_) {
    for (const auto& c : el.chain) {
      double d = -c.gap;
      for (const auto& [j, aj] : c.a) d += aj * q[j];
      e += contact_energy(c.law, d);
    }
    const CamContactState st = cam_state(el, speed_.at(t).angle_rad, y);
    e += contact_energy(el.cam.law, st.lift.lift_m + st.wn - q[st.xt]);
  }
  return e;
}

}  // namespace valvetrain_hil::model
