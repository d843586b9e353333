"""An independent implementation of one valve-train element on a rigid camshaft, written from
the physics (config/README.md, DESIGN.md), not from the C++: the periodic smoothing spline of
the lift table, the chain of masses, springs and smooth unilateral contacts, the distributed
spring, the preloads, and the quasi-static start. Integrated with scipy's solve_ivp."""
import math

import numpy as np
import scipy.integrate
import scipy.linalg
import scipy.optimize
import yaml

TWO_PI = 2 * math.pi


class Yaml12Loader(yaml.SafeLoader):
    """PyYAML follows YAML 1.1, where 3.0e8 (no exponent sign) is a string; our files are
    YAML 1.2 as yaml-cpp reads them."""


Yaml12Loader.add_implicit_resolver(
    "tag:yaml.org,2002:float",
    __import__("re").compile(r"^[-+]?(\d+\.?\d*|\.\d+)([eE][-+]?\d+)?$"),
    list("-+0123456789."))


def load_engine(path):
    return yaml.load(open(path), Loader=Yaml12Loader)


class PeriodicSmoothingSpline:
    """Minimises sum w_i (y_i - f_i)^2 + lam int f''^2 over one period (Reinsch, periodic),
    solved densely here."""

    def __init__(self, x, y, period, lam):
        x, y = np.asarray(x, float), np.asarray(y, float)
        n = len(x)
        h = np.diff(np.append(x, x[0] + period))
        Q = np.zeros((n, n))
        R = np.zeros((n, n))
        for i in range(n):
            im, ip = (i - 1) % n, (i + 1) % n
            Q[i, im] += 1 / h[im]
            Q[i, i] += -1 / h[im] - 1 / h[i]
            Q[i, ip] += 1 / h[i]
            R[i, im] += h[im] / 6
            R[i, i] += (h[im] + h[i]) / 3
            R[i, ip] += h[i] / 6
        winv = 2 / (h + np.roll(h, 1))
        gamma = np.linalg.solve(R + lam * Q @ np.diag(winv) @ Q, Q @ y)
        self.a = y - lam * winv * (Q @ gamma)
        self.c = gamma
        self.x, self.h, self.period, self.n = x, h, period, n

    def __call__(self, t):
        """Value, first and second derivative."""
        xw = (t - self.x[0]) % self.period + self.x[0]
        i = min(int(np.searchsorted(self.x, xw, side="right")) - 1, self.n - 1)
        ip = (i + 1) % self.n
        h, u = self.h[i], xw - self.x[i]
        a0, a1, c0, c1 = self.a[i], self.a[ip], self.c[i], self.c[ip]
        b = (a1 - a0) / h - h * (2 * c0 + c1) / 6
        d = (c1 - c0) / (6 * h)
        return (a0 + u * (b + u * (c0 / 2 + u * d)), b + u * (c0 + 3 * d * u), c0 + 6 * d * u)


def smooth_contact(k, c, w, d, dr):
    """Force of the smooth unilateral contact law: quadratic blend over |d| < w, clipped at 0."""
    if d <= -w:
        return 0.0
    if d >= w:
        el, fade = k * d, 1.0
    else:
        el, fade = k * (d + w) ** 2 / (4 * w), (d + w) / (2 * w)
    return max(0.0, el + c * dr * fade)


class Element:
    """DOFs: tappet, pushrod lower, pushrod upper, rocker angle, rocker pivot, valve upper,
    valve lower, spring inner nodes from the head end. Coordinates positive in the opening
    direction (tappet up, valve down)."""

    def __init__(self, engine, cam_name, cam_rpm, start_angle):
        cams = {c["name"]: c for c in engine["cams"]}
        cam = cams[cam_name]
        p = engine["valve_train"]["defaults"]
        prof = engine["profiles"][cam["profile"]]
        a, s = prof["angle_rad"][:-1], prof["lift_m"][:-1]
        self.lift = PeriodicSmoothingSpline(a, s, TWO_PI, prof["smoothing_lambda_rad4"])
        order = engine["phasing"]["firing_order"]
        tdc = TWO_PI * order.index(cam["cylinder"]) / len(order)
        centre = engine["phasing"]["inlet_lobe_centre_rad" if cam["kind"] == "inlet" else "exhaust_lobe_centre_rad"]
        self.centre = (tdc + centre) % TWO_PI
        self.omega = cam_rpm * math.pi / 30
        self.theta0 = start_angle

        sp = p["spring"]
        n = sp["elements"]
        m_active = sp["mass_kg"] * sp["active_coils"] / sp["total_coils"]
        dead = 0.5 * (sp["mass_kg"] - m_active)
        mn = m_active / n
        ro, va, pr, co = p["rocker"], p["valve"], p["pushrod"], p["contacts"]
        self.mass = np.array([p["tappet"]["mass_kg"], pr["mass_kg"] / 2, pr["mass_kg"] / 2,
                              ro["inertia_kg_m2"], ro["mass_kg"],
                              va["upper_mass_kg"] + mn / 2 + dead, va["lower_mass_kg"]] + [mn] * (n - 1))
        self.ndof = len(self.mass)
        lp = ro["pushrod_arm_m"]
        lv = ro["ratio"] * lp
        self.preload = sp["preload_N"]
        self.bias_torque = ro["return_preload_N"] * lp
        # connection: (name, unilateral, k, zeta, gap, {dof: coefficient}, input coefficient, reference load)
        f0r = sp["preload_N"] * ro["ratio"]
        conns = [
            ("cam", True, co["cam_tappet_stiffness_N_m"], co["damping_ratio"], 0.0, {0: -1.0}, 1.0, f0r),
            ("tp", True, co["tappet_pushrod_stiffness_N_m"], co["damping_ratio"], 0.0, {0: 1.0, 1: -1.0}, 0.0, f0r),
            ("pushrod", False, pr["stiffness_N_m"], pr["damping_ratio"], 0.0, {1: 1.0, 2: -1.0}, 0.0, 0),
            ("pr", True, co["pushrod_rocker_stiffness_N_m"], co["damping_ratio"], 0.0, {2: 1.0, 3: -lp, 4: -1.0}, 0.0, f0r),
            ("pedestal", False, ro["pedestal_stiffness_N_m"], ro["damping_ratio"], 0.0, {4: 1.0}, 0.0, 0),
            ("rv", True, co["rocker_valve_stiffness_N_m"], co["damping_ratio"], p["lash_m"], {3: lv, 4: -1.0, 5: -1.0}, 0.0, sp["preload_N"]),
            ("stem", False, va["stem_stiffness_N_m"], va["damping_ratio"], 0.0, {5: 1.0, 6: -1.0}, 0.0, 0),
            ("seat", True, co["valve_seat_stiffness_N_m"], co["damping_ratio"], 0.0, {6: -1.0}, 0.0, sp["preload_N"]),
        ]
        self.conns = []
        for name, uni, k, zeta, gap, a, ain, ref in conns:
            m_eff = 1.0 / sum(aj * aj / self.mass[j] for j, aj in a.items())
            c = 2 * zeta * math.sqrt(k * m_eff)
            self.conns.append((name, uni, k, c, gap, a, ain, 0.01 * ref / k if uni else 0.0))
        kseg = n * sp["rate_N_m"]
        w1 = 2 * math.sqrt(kseg / mn) * math.sin(math.pi / (2 * n))
        cseg = 2 * sp["damping_ratio"] * kseg / w1
        for i in range(n):
            a = {}
            if i > 0:
                a[7 + i - 1] = -1.0
            a[5 if i == n - 1 else 7 + i] = 1.0
            self.conns.append((f"spring{i}", False, kseg, cseg, 0.0, a, 0.0, 0.0))

    def cam_input(self, t):
        s, s1, _ = self.lift(self.theta0 + self.omega * t - self.centre)
        return s, s1 * self.omega

    def forces(self, t, q, v, quasi_static=False):
        u, ud = self.cam_input(t)
        if quasi_static:
            ud = 0.0
        f = np.zeros(self.ndof)
        f[5] -= self.preload
        f[3] -= self.bias_torque
        out = {}
        for name, uni, k, c, gap, a, ain, w in self.conns:
            d = ain * u - gap + sum(aj * q[j] for j, aj in a.items())
            dr = ain * ud + sum(aj * v[j] for j, aj in a.items())
            F = smooth_contact(k, c, w, d, dr) if uni else k * d + c * dr
            for j, aj in a.items():
                f[j] -= aj * F
            out[name] = F
        return f, out

    def rhs(self, t, y):
        q, v = y[:self.ndof], y[self.ndof:]
        f, _ = self.forces(t, q, v)
        return np.concatenate([v, f / self.mass])

    def initial_state(self):
        # Continuation in the lift scale would be needed mid-lift; the test starts on the base
        # circle, where a direct solve converges.
        # Unknowns in micrometres (microradians for the rocker), residual in newtons.
        scale = np.full(self.ndof, 1e-6)
        sol = scipy.optimize.root(lambda z: self.forces(0.0, z * scale, np.zeros(self.ndof), True)[0],
                                  np.zeros(self.ndof), method="lm", options={"xtol": 1e-15, "ftol": 1e-15})
        q = sol.x * scale
        residual = np.abs(self.forces(0.0, q, np.zeros(self.ndof), True)[0]).max()
        if residual > 1e-6:
            raise RuntimeError(f"static equilibrium not found (residual {residual} N)")
        return np.concatenate([q, np.zeros(self.ndof)])


def simulate(engine_path, cam_name, cam_rpm, start_angle, times):
    engine = load_engine(engine_path)
    el = Element(engine, cam_name, cam_rpm, start_angle)
    y0 = el.initial_state()
    sol = scipy.integrate.solve_ivp(el.rhs, (0.0, times[-1]), y0, method="Radau", t_eval=times,
                                    rtol=1e-8, atol=1e-12, max_step=2e-5)
    if not sol.success:
        raise RuntimeError(sol.message)
    normal, accel = [], []
    for k, t in enumerate(sol.t):
        y = sol.y[:, k]
        f, out = el.forces(t, y[:el.ndof], y[el.ndof:])
        normal.append(out["cam"])
        accel.append(f[6] / el.mass[6])
    return np.array(normal), np.array(accel)
