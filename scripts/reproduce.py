#!/usr/bin/env python3
"""The seed paper's results, figure by figure, from the default configuration: runs
`valvetrain simulate` for each of the seed's scenarios with the reference and the real-time
model, computes each claim's number and its verdict against the band fixed in issue 8 (before
our numbers were seen), and writes one PNG per seed figure, `record.json` (every number and
verdict, the configuration's SHA-256) and `README.md` (the table "seed says / we get / band /
verdict", the figures inline).

usage: .venv/bin/python scripts/reproduce.py VALVETRAIN CONFIG OUT_DIR"""
import hashlib
import json
import math
import os
import pathlib
import subprocess
import sys
import tempfile

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from scipy import signal  # noqa: E402

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parents[1] / "test" / "python"))
from rosbags.rosbag1 import Reader  # noqa: E402
import synthetic_bags  # noqa: E402  (our messages registered with rosbags)

MODELS = ("reference", "realtime")
COLOURS = {"reference": "k", "realtime": "tab:red"}
CAM_POSITIONS = {}  # filled from the configuration


class Run:
    """One `valvetrain simulate` run: the CSV columns, and the shaft at every FE node from the bag."""

    def __init__(self, valvetrain, config, work, model, active, rpm, revolutions):
        self.rpm, self.model, self.active = rpm, model, active
        self.period = 60.0 / rpm
        name = f"{model}_{'+'.join(active)}_{rpm}".replace(".", "")
        csv, bag = work / f"{name}.csv", work / f"{name}.bag"
        print(f"reproduce: {model} model, {', '.join(active)} at {rpm} r/min, {revolutions} revolutions", flush=True)
        if not (csv.exists() and bag.exists()):
            subprocess.run([valvetrain, "simulate", config, "--model", model, "--active", ",".join(active),
                            "--cam-rpm", str(rpm), "--duration", f"{revolutions * self.period:.6f}", "--state-rate",
                            "5000", "--out", str(csv), "--out", str(bag), "--quiet"], check=True)
        lines = [line for line in csv.read_text().splitlines() if not line.startswith("#")]
        head = lines[0].split(",")
        data = np.genfromtxt(lines[1:], delimiter=",")
        self.c = {h: data[:, i] for i, h in enumerate(head)}
        self.t = self.c["time_s"]
        store = synthetic_bags.typestore()
        t, y, z, phi = [], [], [], []
        with Reader(bag) as r:
            conns = [c for c in r.connections if c.msgtype == "valvetrain_hil/msg/CamshaftState"]
            for conn, _, raw in r.messages(connections=conns):
                m = store.deserialize_ros1(raw, conn.msgtype)
                t.append(m.model_time)
                y.append(m.deflection_y)
                z.append(m.deflection_z)
                phi.append(m.angular_deviation)
                self.nodes = np.asarray(m.node_position)
        self.shaft_t, self.y, self.z, self.phi = map(np.asarray, (t, y, z, phi))

    def last(self, t=None):
        """Mask of the last revolution (the first ones settle the start)."""
        t = self.t if t is None else t
        return t > t[-1] - self.period

    def col(self, element, quantity):
        return self.c[f"{element}.{quantity}"]

    def node_of(self, cam):
        return int(np.argmin(np.abs(self.nodes - CAM_POSITIONS[cam])))

    def bending_at(self, cam):
        """Deflection magnitude [m] at a cam's node, over the last revolution (shaft grid)."""
        k, n = self.last(self.shaft_t), self.node_of(cam)
        return self.shaft_t[k], np.hypot(self.y[k, n], self.z[k, n])

    def angle_at(self, cam):
        k = self.last(self.shaft_t)
        return self.shaft_t[k], self.phi[k, self.node_of(cam)]

    def cam_angle_deg(self, t):
        w = self.rpm * math.pi / 30
        return np.degrees(np.mod(w * t, 2 * math.pi))

    def lifting(self, cam, t):
        """Whether cam's kinematic lift is above zero at times t (from the CSV of a run that has it)."""
        return np.interp(t, self.t, self.col(cam, "lift_kin_m")) > 1e-6


def row(rows, figure, claim, seed, band, results, why=""):
    """results: {model: (text, verdict)}"""
    rows.append({"figure": figure, "claim": claim, "seed": seed, "band": band,
                 "ours": {m: results[m][0] for m in results}, "verdict": {m: bool(results[m][1]) for m in results},
                 "why": why})


def save(fig, path):
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def finish_panels(fig, ax, title, path):
    """The eight-element figures: one panel per model against cam angle, one legend of the cams."""
    ax[0].legend(fontsize=7, ncol=8)
    ax[0].set_title(title)
    ax[-1].set_xlabel("cam angle [deg]")
    save(fig, path)


def local_maxima(v):
    return [i for i in range(1, len(v) - 1) if v[i] > v[i - 1] and v[i] >= v[i + 1]]


def order_amplitudes(run, x, t):
    """Synchronous average over the whole revolutions after the first, resampled to 512 points,
    and its order amplitudes."""
    w = run.rpm * math.pi / 30
    theta = w * t
    revs = int(theta[-1] / (2 * math.pi) + 0.01)  # the run ends a sample short of its last turn
    grid = np.arange(512) / 512 * 2 * math.pi
    cycles = [np.interp(grid + 2 * math.pi * r, theta, x) for r in range(1, revs)]
    avg = np.mean(cycles, axis=0)
    amp = 2 * np.abs(np.fft.rfft(avg)) / len(avg)
    return avg, amp


def fig7_9(runs, out, rows):
    # Fig. 7: pushrod force at 900 r/min.
    fig, ax = plt.subplots(figsize=(9, 4))
    for m in MODELS:
        r = runs[("In.2",), 900, m]
        k = r.last()
        a = r.cam_angle_deg(r.t[k])
        o = np.argsort(a)
        ax.plot(a[o], r.col("In.2", "pushrod_force_N")[k][o], COLOURS[m], lw=0.8, label=f"{m} model")
    ax.set(xlabel="cam angle [deg]", ylabel="pushrod force [N]", title="Fig. 7: In.2 alone, pushrod force at 900 r/min")
    ax.legend(fontsize=8)
    ax.grid(alpha=0.3)
    save(fig, out / "fig07_pushrod_force.png")
    # Fig. 8-9: valve acceleration at 700 r/min, in time and frequency.
    fig8, ax8 = plt.subplots(2, 1, figsize=(9, 6), sharex=True, gridspec_kw={"height_ratios": [3, 1]})
    fig9, (ax9, ax9o) = plt.subplots(2, 1, figsize=(9, 7))
    peak, orders = {}, {}
    for m in MODELS:
        r = runs[("In.2",), 700, m]
        x, t = r.col("In.2", "valve_accel_mps2"), r.t
        k = r.last()
        a = r.cam_angle_deg(t[k])
        o = np.argsort(a)
        ax8[0].plot(a[o], x[k][o], COLOURS[m], lw=0.6, label=f"{m} model")
        if m == "reference":
            ax8[1].plot(a[o], 1e3 * r.col("In.2", "lift_kin_m")[k][o], "tab:blue", lw=1)
        settled = t > r.period
        f, p = signal.welch(x[settled], fs=20000, nperseg=min(8192, settled.sum()))
        ax9.semilogy(f, p, COLOURS[m], lw=0.7, label=f"{m} model")
        band = (f > 300) & (f < 1500)
        j = max(local_maxima(p[band]), key=lambda q: p[band][q])
        peak[m] = f[band][j]
        _, amp = order_amplitudes(r, x, t)
        ax9o.bar(np.arange(1, 21) + (0.2 if m == "realtime" else -0.2), amp[1:21], 0.4, color=COLOURS[m], label=m)
        below = amp[:11]
        orders[m] = [q for q in local_maxima(below) if q < 10]
    ax8[0].set(ylabel="valve acceleration [m/s$^2$]", title="Fig. 8: In.2 alone, valve acceleration at 700 r/min")
    ax8[0].legend(fontsize=8)
    ax8[1].set(xlabel="cam angle [deg]", ylabel="cam lift [mm]")
    for a in ax8:
        a.grid(alpha=0.3)
    save(fig8, out / "fig08_valve_acceleration.png")
    ax9.axvspan(735 * 0.97, 735 * 1.03, color="tab:green", alpha=0.2, label="735 Hz +- 3 %")
    ax9.set(xlim=(0, 3000), xlabel="frequency [Hz]", ylabel="PSD [(m/s$^2$)$^2$/Hz]",
            title="Fig. 9: valve acceleration spectrum at 700 r/min (Welch, Hann, 8192)")
    ax9.legend(fontsize=8)
    ax9.grid(alpha=0.3, which="both")
    ax9o.set(xlabel="cam order", ylabel="amplitude [m/s$^2$]", xticks=range(1, 21),
             title="order spectrum of the synchronous average")
    ax9o.legend(fontsize=8)
    save(fig9, out / "fig09_valve_acceleration_spectrum.png")
    row(rows, "9", "a valve-train peak near the 63rd harmonic of 11.67 Hz", "735 Hz", "735 Hz +- 3 %",
        {m: (f"{peak[m]:.0f} Hz (order {peak[m] / 11.667:.1f})", abs(peak[m] / 735 - 1) <= 0.03) for m in MODELS},
        "the configuration is calibrated to 735 Hz for the element on a rigid shaft (the seed's modal "
        "analysis); on the flexible shaft the overall mode is 674 Hz (valvetrain modes), and that is what rings")
    row(rows, "9", "the 3rd and 7th cam harmonics among the local maxima of the order spectrum below order 10",
        "3rd and 7th", "both among the local maxima",
        {m: (f"local maxima at orders {orders[m]}", 3 in orders[m] and 7 in orders[m]) for m in MODELS})


def fig11(runs, out, rows):
    fig, ax = plt.subplots(5, 1, figsize=(9, 12), sharex=True)
    res = {key: {} for key in ("force", "defl", "film", "friction", "tangential")}
    for m in MODELS:
        r = runs[("In.2",), 1100, m]
        k = r.last()
        order = np.argsort(r.cam_angle_deg(r.t[k]))
        a = r.cam_angle_deg(r.t[k])[order]
        g = lambda q: r.col("In.2", q)[k][order]  # noqa: E731
        lift = g("lift_kin_m")
        pseudo = np.gradient(np.gradient(lift, np.radians(a)), np.radians(a))  # s'' [m/rad^2]
        pseudo = np.convolve(pseudo, np.ones(9) / 9, mode="same")  # the table's differencing noise
        fn, film, fr, dn, dt = g("normal_force_N"), g("film_thickness_m"), g("friction_force_N"), \
            g("deflection_normal_m"), g("deflection_tangential_m")
        event = lift > 1e-6
        positive = event & (pseudo > 0)
        # The two positive phases: the opening and the closing flank (either side of the nose).
        nose = np.argmax(np.where(event, lift, -1))
        phases = [positive & (np.arange(len(a)) < nose), positive & (np.arange(len(a)) > nose)]
        offsets, film_peaks, interior = [], [], True
        for ph in phases:
            idx = np.flatnonzero(ph)
            i_acc, i_fn = idx[np.argmax(pseudo[idx])], idx[np.argmax(fn[idx])]
            offsets.append(abs(a[i_fn] - a[i_acc]))
            fidx = idx[np.isfinite(film[idx])]
            i_film = fidx[np.argmax(film[fidx])]
            interior = interior and fidx[0] < i_film < fidx[-1]
            film_peaks.append(film[i_film])
        res["force"][m] = (f"force maxima {offsets[0]:.1f} and {offsets[1]:.1f} deg from the s'' peaks",
                           max(offsets) <= 10)
        ok = np.isfinite(dn) & event
        rr = abs(np.corrcoef(dn[ok], fn[ok])[0, 1])
        res["defl"][m] = (f"|r| = {rr:.3f}", rr >= 0.9)
        big = max(film_peaks)
        res["film"][m] = (f"maxima {1e6 * film_peaks[0]:.2f} and {1e6 * film_peaks[1]:.2f} um"
                          + ("" if interior else " (one at its phase's edge)"), interior and 0.5e-6 <= big <= 1.2e-6)
        i_fr = np.argmax(np.abs(np.where(event, fr, 0)))
        res["friction"][m] = (f"largest at {a[i_fr]:.0f} deg, s'' {'<' if pseudo[i_fr] < 0 else '>='} 0",
                              pseudo[i_fr] < 0)
        ratio = np.nanmax(np.abs(dt)) / np.nanmax(np.abs(dn))
        res["tangential"][m] = (f"tangential / normal = {ratio:.3f}", ratio < 0.2)
        for axi, v, lab in zip(ax, (pseudo * 1e3, fn, 1e6 * dn, 1e6 * film, fr),
                               ("s'' [mm/rad$^2$]", "normal force [N]", "normal deflection [um]", "film [um]",
                                "friction force [N]")):
            axi.plot(a, v, COLOURS[m], lw=0.8, label=f"{m} model")
            axi.set_ylabel(lab, fontsize=8)
            axi.grid(alpha=0.3)
    ax[0].set_title("Fig. 11: In.2 alone at 1100 r/min, at the cam")
    ax[0].legend(fontsize=8)
    ax[-1].set_xlabel("cam angle [deg]")
    save(fig, out / "fig11_cam_contact.png")
    row(rows, "11", "normal force maxima at the positive peaks of the cam pseudo acceleration", "at the peaks",
        "within 10 deg of each", res["force"])
    row(rows, "11", "normal deflection at the cam shaped like the normal force", "same shape", "|Pearson r| >= 0.9",
        res["defl"])
    row(rows, "11", "film thickness: two maxima in the positive phases, the larger", "about 0.8 um",
        "interior maxima, larger in 0.5-1.2 um", res["film"],
        "the larger maximum is a spike where the tappet leaves the cam at the end of the closing flank (the "
        "film as its load vanishes, fig. 11); the smooth maxima of the two flanks, about 1.16 um, lie in the band")
    row(rows, "11", "friction force largest in the negative phase of the pseudo acceleration", "negative phase",
        "max |friction| where s'' < 0", res["friction"])
    row(rows, "11", "peak tangential deflection below a fifth of the normal", "below 1/5", "< 0.2", res["tangential"])


def fig12_14(runs, out, rows):
    fig12, ax12 = plt.subplots(figsize=(9, 4))
    fig13, ax13 = plt.subplots(figsize=(9, 4))
    fig14, ax14 = plt.subplots(2, 1, figsize=(9, 6), sharex=True)
    rise, fluct, bound = {}, {}, {}
    for m in MODELS:
        peaks, angles = {}, {}
        for active in (("In.2",), ("Ex.2",), ("In.2", "Ex.2")):
            r = runs[active, 1100, m]
            t, d = r.bending_at("In.2")
            peaks[active] = d.max()
            ta, phi = r.angle_at("In.2")
            angles[active] = np.abs(phi).max()
            o = np.argsort(r.cam_angle_deg(t))
            style = {("In.2",): ":", ("Ex.2",): "--", ("In.2", "Ex.2"): "-"}[active]
            ax12.plot(r.cam_angle_deg(t)[o], 1e6 * d[o], color=COLOURS[m], ls=style, lw=0.8,
                      label=f"{m}: {'+'.join(active)}")
            oa = np.argsort(r.cam_angle_deg(ta))
            ax14[0 if m == "reference" else 1].plot(r.cam_angle_deg(ta)[oa], 1e3 * phi[oa], color=COLOURS[m], ls=style,
                                                   lw=0.8, label='+'.join(active))
            if active != ("Ex.2",):
                k = r.last(r.shaft_t)
                ax13.plot(1e3 * r.nodes, 1e6 * np.hypot(r.y[k], r.z[k]).max(axis=0), color=COLOURS[m], ls=style, lw=1,
                          label=f"{m}: {'+'.join(active)}")
            if active == ("In.2", "Ex.2"):
                both = r
        extra = peaks[("In.2", "Ex.2")] - max(peaks[("In.2",)], peaks[("Ex.2",)])
        rise[m] = (f"{1e6 * extra:+.2f} um ({1e6 * peaks[('In.2', 'Ex.2')]:.2f} against {1e6 * peaks[('In.2',)]:.2f} "
                   f"alone)", 2e-6 <= extra <= 8e-6)
        ta, phi = both.angle_at("In.2")
        overlap = both.lifting("In.2", ta) & both.lifting("Ex.2", ta)
        p, n = phi[overlap].max(), phi[overlap].min()
        diff = abs(abs(p) - abs(n)) / max(abs(p), abs(n))
        fluct[m] = (f"+{1e3 * p:.3f} / {1e3 * n:.3f} mrad, {100 * diff:.0f} % apart", p > 0 > n and diff < 0.3)
        ratio = angles[("In.2", "Ex.2")] / max(angles[("In.2",)], angles[("Ex.2",)])
        bound[m] = (f"{ratio:.3f} x the larger alone", ratio <= 1.1)
    ax12.set(xlabel="cam angle [deg]", ylabel="bending deflection at In.2 [um]",
             title="Fig. 12: deflection at In.2, In.2 and Ex.2 alone and together, 1100 r/min")
    ax12.legend(fontsize=7, ncol=2)
    ax12.grid(alpha=0.3)
    save(fig12, out / "fig12_overlap_deflection.png")
    for pos in CAM_POSITIONS.values():
        ax13.axvline(1e3 * pos, color="tab:gray", lw=0.5, ls=":")
    ax13.set(xlabel="position along the shaft [mm]", ylabel="peak deflection over a revolution [um]",
             title="Fig. 13: deflection along the whole shaft (every FE node), one and two elements, 1100 r/min")
    ax13.legend(fontsize=7)
    ax13.grid(alpha=0.3)
    save(fig13, out / "fig13_deflection_along_shaft.png")
    for axi, m in zip(ax14, MODELS):
        axi.set_ylabel(f"{m}: angle at In.2 [mrad]", fontsize=8)
        axi.legend(fontsize=7)
        axi.grid(alpha=0.3)
    ax14[0].set_title("Fig. 14: angular vibration at In.2 with In.2, Ex.2 and both, 1100 r/min")
    ax14[1].set_xlabel("cam angle [deg]")
    save(fig14, out / "fig14_angular_vibration_overlap.png")
    row(rows, "12", "the overlap raises the peak bending deflection at In.2 above either alone", "by 4.2 um",
        "by 2-8 um", rise,
        "the shaft's diameters are our design values (config/README.md; the seed's are not recoverable from its "
        "copy): it deflects about 40 um at In.2 alone, and the overlap adds about 30 % to that")
    row(rows, "14", "during the overlap two consecutive fluctuations of opposite sign, peaks differing by under 30 %",
        "opposite sign, similar size", "opposite sign, < 30 %", fluct,
        "the opening flank's contact force, where the valve train's ringing starts, is the larger (1.8 against "
        "1.1 kN on the closing flank at 1100 r/min, fig. 11), and friction resists on both, so the resisting "
        "(negative) swing exceeds the assisting one")
    row(rows, "14", "the peak with both not above the larger alone by more than 10 %", "not much above",
        "<= 1.1 x", bound)


def overlap_windows(run, t, cylinder_pairs):
    return {c: run.lifting(i, t) & run.lifting(e, t) for c, (i, e) in cylinder_pairs.items()}


def fig15_17(runs, out, rows, cams):
    pairs = {c: (f"In.{c}", f"Ex.{c}") for c in range(1, 5)}
    # Fig. 15: eight elements at 900 r/min, bending at every cam. "The bending deflection" is
    # the shaft's: the largest at any cam (the seed's largest, at cylinder 2's overlap while
    # Ex.1 lifts, is not at cylinder 2's own cams).
    fig, ax = plt.subplots(2, 1, figsize=(10, 7), sharex=True)
    rises, largest = {}, {}
    for axi, m in zip(ax, MODELS):
        r = runs[tuple(cams), 900, m]
        t, _ = r.bending_at("In.1")
        d = {cam: r.bending_at(cam)[1] for cam in cams}
        shaft = np.max(np.array(list(d.values())), axis=0)
        win = overlap_windows(r, t, pairs)
        a = r.cam_angle_deg(t)
        peak_overlap, risen = {}, []
        for c in pairs:
            peak_overlap[c] = shaft[win[c]].max()
            # Against the 30 deg before the overlap begins (a window may wrap through 0 deg).
            inside = np.sort(a[win[c]])
            gaps = np.diff(np.append(inside, inside[0] + 360))
            start = inside[(np.argmax(gaps) + 1) % len(inside)]  # after the largest circular gap
            before = (np.mod(start - a, 360) <= 30) & ~win[c]
            if peak_overlap[c] > shaft[before].max():
                risen.append(c)
        top = max(peak_overlap, key=peak_overlap.get)
        i_top = np.flatnonzero(win[top])[np.argmax(shaft[win[top]])]
        ex1 = r.lifting("Ex.1", t[i_top:i_top + 1])[0]
        rises[m] = ("rises at " + (", ".join(f"cyl. {c}" for c in risen) or "none"), len(risen) == len(pairs))
        largest[m] = (f"largest at cyl. {top}'s overlap ({1e6 * peak_overlap[top]:.1f} um at "
                      f"{a[i_top]:.0f} deg), Ex.1 {'lifting' if ex1 else 'not lifting'}", top == 2 and ex1)
        o = np.argsort(a)
        for cam in cams:
            axi.plot(a[o], 1e6 * d[cam][o], lw=0.7, label=cam)
        for c in pairs:
            w = win[c][o]
            axi.fill_between(a[o], 0, 1e6 * max(x.max() for x in d.values()), where=w, color="tab:gray", alpha=0.15,
                             lw=0)
        axi.set_ylabel(f"{m}: bending [um]", fontsize=8)
        axi.grid(alpha=0.3)
    finish_panels(fig, ax, "Fig. 15: eight elements at 900 r/min, deflection at every cam (grey: inlet/exhaust overlaps)",
                  out / "fig15_eight_elements_deflection.png")
    row(rows, "15", "the bending deflection rises at every inlet/exhaust overlap", "every overlap",
        "the shaft's largest (any cam) in each overlap above that in the 30 deg before it", rises)
    row(rows, "15", "the largest at cylinder 2's overlap, while Ex.1 is lifting", "cyl. 2, Ex.1 lifting",
        "cyl. 2 and Ex.1 lift > 0 there", largest,
        "cylinder 4's overlap peak and cylinder 2's (at Ex.1's cam, Ex.1 lifting) are within a few per cent of "
        "each other; which is the larger is not fixed by the calibration to the 735 Hz mode")
    # Fig. 16-17: eight elements at 700 r/min, angular vibration.
    fig, ax = plt.subplots(2, 1, figsize=(10, 7), sharex=True)
    fig17, ax17 = plt.subplots(figsize=(9, 4))
    growing, where, spec = {}, {}, {}
    by_position = sorted(cams, key=lambda c: CAM_POSITIONS[c])
    for axi, m in zip(ax, MODELS):
        r = runs[tuple(cams), 700, m]
        t, _ = r.angle_at("In.1")
        phi = {cam: r.angle_at(cam)[1] for cam in cams}
        amp = [np.ptp(phi[c]) for c in by_position]
        mono = all(b >= a * 0.99 for a, b in zip(amp, amp[1:]))
        growing[m] = ("peak-to-peak " + ", ".join(f"{1e3 * x:.2f}" for x in amp) + " mrad from the input end", mono)
        allphi = np.array([np.abs(phi[c]) for c in cams])
        i = np.unravel_index(np.argmax(allphi), allphi.shape)
        ti = t[i[1]:i[1] + 1]
        at = r.lifting("In.3", ti)[0] and r.lifting("Ex.4", ti)[0]
        lifting_now = [c for c in cams if r.lifting(c, ti)[0]]
        where[m] = (f"largest at {cams[i[0]]}, {r.cam_angle_deg(ti)[0]:.0f} deg, lifting: {', '.join(lifting_now)}", at)
        far = by_position[-1]
        k = r.shaft_t > 0
        _, amp_o = order_amplitudes(r, r.phi[:, r.node_of(far)][k], r.shaft_t[k])
        top2 = sorted(np.argsort(amp_o[1:10])[-2:] + 1)
        spec[m] = (f"two largest below order 10 at {far}: orders {top2[0]} and {top2[1]}", top2 == [1, 4])
        ax17.bar(np.arange(1, 13) + (0.2 if m == "realtime" else -0.2), 1e3 * amp_o[1:13], 0.4, color=COLOURS[m], label=m)
        a = r.cam_angle_deg(t)
        o = np.argsort(a)
        for c in by_position:
            axi.plot(a[o], 1e3 * phi[c][o], lw=0.7, label=c)
        axi.set_ylabel(f"{m}: angle [mrad]", fontsize=8)
        axi.grid(alpha=0.3)
    finish_panels(fig, ax, "Fig. 16: eight elements at 700 r/min, angular vibration at every cam",
                  out / "fig16_angular_vibration.png")
    ax17.set(xlabel="cam order", ylabel="amplitude [mrad]", xticks=range(1, 13),
             title=f"Fig. 17: order spectrum of the angular vibration at {by_position[-1]}, 700 r/min")
    ax17.legend(fontsize=8)
    ax17.grid(alpha=0.3, axis="y")
    save(fig17, out / "fig17_angular_vibration_spectrum.png")
    row(rows, "16", "angular vibration at every cam, its amplitude growing with distance from the input end",
        "growing", "peak-to-peak non-decreasing along the shaft (1 %)", growing)
    row(rows, "16", "the largest at the In.3 / Ex.4 overlap", "In.3 / Ex.4 overlap", "both lifting there", where)
    row(rows, "17", "below order 10 the two largest peaks are orders 1 and 4", "orders 1 and 4",
        "the two largest amplitudes of orders 1-9", spec,
        "the firing order's phasing (0, 90, 180, 270 deg) weights orders 1 and 3 alike for any difference "
        "between the cylinders' contributions at the far cam, so the single lobe's torque, a resist-then-assist "
        "doublet about 120 deg wide whose content lies near order 3, makes order 3 the larger")


def write_readme(out, record):
    lines = ["# Reproduction of the seed paper", "",
             "Generated by `make reproduce` (`scripts/reproduce.py`) from the default configuration "
             f"(`{record['config']}`, SHA-256 `{record['config_sha256']}`); do not edit by hand. The bands were fixed in "
             "issue 8 before any of our numbers were seen; the configuration is calibrated only to the 735 Hz mode. "
             "Every number below is computed from the runs by the script, as is every verdict. "
             "`test/python/test_reproduction.py` fails when the configuration no longer has this hash or a verdict "
             "changes.", "",
             "| fig. | seed says | we get: reference model | verdict | we get: real-time model | verdict | band |",
             "|---|---|---|---|---|---|---|"]
    cell = lambda text: str(text).replace("|", "\\|")  # noqa: E731
    for r in record["rows"]:
        v = {m: "pass" if r["verdict"][m] else "**fail**" for m in MODELS}
        lines.append(f"| {r['figure']} | {cell(r['claim'])}: {cell(r['seed'])} | {cell(r['ours']['reference'])} | "
                     f"{v['reference']} | {cell(r['ours']['realtime'])} | {v['realtime']} | {cell(r['band'])} |")
    lines += ["", "Where we differ:", ""]
    for r in record["rows"]:
        if not all(r["verdict"].values()):
            lines.append(f"- Fig. {r['figure']}, {r['claim']}: " + (r["why"] or "not explained yet.") )
    lines.append("")
    for png in sorted(out.glob("fig*.png")):
        lines += [f"![{png.stem}]({png.name})", ""]
    (out / "README.md").write_text("\n".join(lines))


def main(valvetrain, config, out):
    out = pathlib.Path(out)
    out.mkdir(parents=True, exist_ok=True)
    cfg = pathlib.Path(config)
    import yaml  # Debian's python3-yaml: the cam positions for the node lookup
    doc = yaml.safe_load(cfg.read_text())
    cams = [c["name"] for c in doc["cams"]]
    CAM_POSITIONS.update({c["name"]: c["position_m"] for c in doc["cams"]})
    scenarios = [(("In.2",), 900, 2), (("In.2",), 700, 6), (("In.2",), 1100, 2), (("Ex.2",), 1100, 2),
                 (("In.2", "Ex.2"), 1100, 2), (tuple(cams), 900, 2), (tuple(cams), 700, 2)]
    rows = []
    # VT_REPRODUCE_WORK keeps the runs between invocations (to work on the analysis); by default
    # they go with a temporary directory.
    keep = os.environ.get("VT_REPRODUCE_WORK")
    with tempfile.TemporaryDirectory() as tmp:
        work = pathlib.Path(keep or tmp)
        work.mkdir(parents=True, exist_ok=True)
        runs = {(a, rpm, m): Run(valvetrain, config, work, m, list(a), rpm, revs)
                for a, rpm, revs in scenarios for m in MODELS}
        fig7_9(runs, out, rows)
        fig11(runs, out, rows)
        fig12_14(runs, out, rows)
        fig15_17(runs, out, rows, cams)
    record = {"config": str(cfg), "config_sha256": hashlib.sha256(cfg.read_bytes()).hexdigest(), "rows": rows}
    (out / "record.json").write_text(json.dumps(record, indent=1) + "\n")
    write_readme(out, record)
    for r in rows:
        print(f"Fig. {r['figure']:>2}: {r['claim'][:70]:70s} reference {'pass' if r['verdict']['reference'] else 'FAIL'}"
              f", real-time {'pass' if r['verdict']['realtime'] else 'FAIL'}")
    print(f"reproduce: {out}/README.md")


if __name__ == "__main__":
    if len(sys.argv) != 4:
        sys.exit(__doc__)
    main(*sys.argv[1:])
