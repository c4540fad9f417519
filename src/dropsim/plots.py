"""Figures from a DropResult (the only module that imports matplotlib).

Every function takes a result and an optional ``ax``; ``save_drop_figures`` writes the run
folder's PNGs. Axes carry units; displacements are shown in mm, forces in N.
"""

from __future__ import annotations

from pathlib import Path

import matplotlib.pyplot as plt
import numpy as np

from .solver import DropResult


def _journal_rel(result: DropResult, b: int) -> tuple[np.ndarray, np.ndarray]:
    s = result.system
    j = s.contact_dofs[b]
    return result.u[:, j[0]], result.u[:, j[1]]


def orbit(result: DropResult, b: int, ax=None):
    """Journal centre orbit (casing frame B) inside the clearance circle of bearing b."""
    ax = ax or plt.subplots(figsize=(5, 5))[1]
    brg = result.system.bearings[b]
    y, z = _journal_rel(result, b)
    th = np.linspace(0, 2 * np.pi, 361)
    c = brg.clearance * 1e3
    ax.plot(c * np.cos(th), c * np.sin(th), "k--", lw=1, label="clearance")
    ax.plot(y * 1e3, z * 1e3, lw=0.6, label="journal centre")
    ax.plot(y[0] * 1e3, z[0] * 1e3, "go", ms=4, label="release")
    ax.set_aspect("equal")
    lim = 1.15 * max(c, np.abs(y).max() * 1e3, np.abs(z).max() * 1e3)
    ax.set_xlim(-lim, lim)
    ax.set_ylim(-lim, lim)
    ax.set_xlabel("y (mm)")
    ax.set_ylabel("z (mm)")
    ax.set_title(f"{brg.name} orbit")
    ax.legend(loc="upper right", fontsize=7)
    return ax


def displacement_history(result: DropResult, ax=None):
    ax = ax or plt.subplots(figsize=(8, 4))[1]
    for b, brg in enumerate(result.system.bearings):
        y, z = _journal_rel(result, b)
        ax.plot(result.t, y * 1e3, lw=0.7, label=f"{brg.name} y")
        ax.plot(result.t, z * 1e3, lw=0.7, label=f"{brg.name} z")
    c = result.system.bearings[0].clearance * 1e3
    ax.axhline(-c, color="k", ls="--", lw=0.8, label="± radial clearance")
    ax.axhline(c, color="k", ls="--", lw=0.8)
    ax.set_xlabel("t (s)")
    ax.set_ylabel("journal displacement (mm)")
    ax.legend(fontsize=7, ncol=4)
    ax.set_title("Journal displacement (casing frame B)")
    return ax


def contact_force_history(result: DropResult, ax=None):
    ax = ax or plt.subplots(figsize=(8, 4))[1]
    for b, brg in enumerate(result.system.bearings):
        ax.plot(
            result.t,
            result.Fn_window_peak[:, b],
            lw=0.7,
            label=f"{brg.name} (peak {result.peaks[b, 0]:.0f} N)",
        )
    ax.set_xlabel("t (s)")
    ax.set_ylabel("normal contact force Fn (N)")
    ax.set_title("Contact force (maximum over each stored interval)")
    ax.legend(fontsize=8)
    return ax


def ring_speed_history(result: DropResult, ax=None):
    ax = ax or plt.subplots(figsize=(8, 4))[1]
    s = result.system
    spin = s.params.rotor.speed_rad_s
    for b, brg in enumerate(s.bearings):
        j = s.contact_dofs[b]
        (line,) = ax.plot(result.t, result.v[:, j[4]], lw=0.9, label=f"{brg.name}")
        ax.axhline(
            spin * brg.journal_radius / brg.ring_radius,
            color=line.get_color(),
            ls=":",
            lw=0.8,
            label=f"{brg.name} rolling, Omega R_j / R_ring",
        )
    ax.set_xlabel("t (s)")
    ax.set_ylabel("inner-ring speed (rad/s)")
    ax.set_title("Inner-ring spin-up")
    ax.legend(fontsize=7)
    return ax


def save_drop_figures(result: DropResult, folder: Path) -> list[Path]:
    folder = Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    paths = []
    nb = len(result.system.bearings)
    fig, axes = plt.subplots(1, nb, figsize=(5 * nb, 5))
    for b in range(nb):
        orbit(result, b, axes[b])
    fig.tight_layout()
    paths.append(folder / "orbit.png")
    fig.savefig(paths[-1], dpi=110)
    plt.close(fig)
    for name, fn in (
        ("displacement.png", displacement_history),
        ("contact_force.png", contact_force_history),
        ("ring_speed.png", ring_speed_history),
    ):
        fig, ax = plt.subplots(figsize=(8, 4))
        fn(result, ax)
        fig.tight_layout()
        paths.append(folder / name)
        fig.savefig(paths[-1], dpi=110)
        plt.close(fig)
    return paths


def campbell_figure(speeds_rpm, mode_sets, criticals, path: Path) -> Path:
    """Campbell diagram: natural frequencies vs speed, forward/backward marked, 1X line."""
    fig, ax = plt.subplots(figsize=(7, 5))
    sp = np.asarray(speeds_rpm, float)
    nmax = max(len(m.frequencies_hz) for m in mode_sets)
    for i in range(nmax):
        for kind, mk, col in (("forward", "^", "tab:red"), ("backward", "v", "tab:blue")):
            xs = [m.speed_rpm for m in mode_sets if i < len(m.whirl) and m.whirl[i] == kind]
            ys = [m.frequencies_hz[i] for m in mode_sets if i < len(m.whirl) and m.whirl[i] == kind]
            ax.plot(xs, ys, mk, color=col, ms=4, label=kind if i == 0 else None)
    ax.plot(sp, sp / 60.0, "k-", lw=1, label="1X")
    for rpm in criticals.get("forward", []):
        if rpm <= sp.max():
            ax.plot(rpm, rpm / 60.0, "ko", mfc="none", ms=8)
    ax.set_xlabel("rotor speed (r/min)")
    ax.set_ylabel("natural frequency (Hz)")
    ax.set_title("Campbell diagram (o: forward 1X critical speeds)")
    ax.legend(fontsize=8)
    ax.set_ylim(bottom=0)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return Path(path)


def flight_figures(frame, fail_at_s: float, drop_s: float, folder: Path) -> list[Path]:
    """Flight history (load factor, body rates, attitude, altitude and Mach) with the AMB
    failure instant and the simulated drop window marked."""
    folder = Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    t = frame["t_s"].to_numpy()
    fig, axes = plt.subplots(4, 1, figsize=(8, 10), sharex=True)
    axes[0].plot(t, frame["nz_g"], lw=0.9, label="Nz (JSBSim)")
    axes[0].set_ylabel("load factor Nz (g)")
    for col, lab in (("p_rad_s", "p"), ("q_rad_s", "q"), ("r_rad_s", "r")):
        axes[1].plot(t, frame[col], lw=0.9, label=lab)
    axes[1].set_ylabel("body rate, inertial (rad/s)")
    for col, lab in (
        ("phi_rad", "bank phi"),
        ("theta_rad", "pitch theta"),
        ("psi_rad", "heading psi"),
    ):
        axes[2].plot(t, np.degrees(frame[col]), lw=0.9, label=lab)
    axes[2].set_ylabel("attitude (deg)")
    axes[3].plot(t, frame["altitude_m"], lw=0.9, color="tab:green", label="altitude")
    axes[3].set_ylabel("altitude (m)")
    ax2 = axes[3].twinx()
    ax2.plot(t, frame["mach"], lw=0.9, color="tab:purple", label="Mach")
    ax2.set_ylabel("Mach (-)")
    ax2.legend(fontsize=7, loc="upper right")
    axes[3].set_xlabel("flight time (s)")
    for ax in axes:
        ax.axvline(fail_at_s, color="r", lw=1.0, ls="--")
        ax.axvspan(fail_at_s, fail_at_s + drop_s, color="r", alpha=0.08)
        ax.legend(fontsize=7, loc="upper left")
    axes[0].set_title(f"Flight (AMB failure at {fail_at_s:.2f} s, dashed; drop window shaded)")
    fig.tight_layout()
    path = folder / "flight.png"
    fig.savefig(path, dpi=110)
    plt.close(fig)
    # the casing motion the rotor feels during the drop (frame B at the engine point)
    m = (t >= fail_at_s - 0.5) & (t <= fail_at_s + drop_s + 0.5)
    fig, axes = plt.subplots(2, 1, figsize=(8, 6), sharex=True)
    for col in ("fx", "fy", "fz"):
        axes[0].plot(t[m], frame[col][m], lw=0.9, label=col)
    axes[0].set_ylabel("specific force at engine, B (m/s^2)")
    for col in ("wx", "wy", "wz"):
        axes[1].plot(t[m], frame[col][m], lw=0.9, label=col)
    axes[1].set_ylabel("casing rate, B (rad/s)")
    axes[1].set_xlabel("flight time (s)")
    for ax in axes:
        ax.axvline(fail_at_s, color="r", lw=1.0, ls="--")
        ax.legend(fontsize=7)
    axes[0].set_title("Casing motion around the failure (frame B)")
    fig.tight_layout()
    path2 = folder / "casing_motion.png"
    fig.savefig(path2, dpi=110)
    plt.close(fig)
    return [path, path2]


# ----------------------------------------------------------------------------- studies
def _orbit_ax(ax, t, yz, clearance, title):
    th = np.linspace(0, 2 * np.pi, 361)
    c = clearance * 1e3
    ax.plot(c * np.cos(th), c * np.sin(th), "k--", lw=0.8)
    ax.plot(yz[:, 0] * 1e3, yz[:, 1] * 1e3, lw=0.4)
    ax.set_aspect("equal")
    lim = 1.15 * max(c, np.abs(yz).max() * 1e3)
    ax.set_xlim(-lim, lim)
    ax.set_ylim(-lim, lim)
    ax.set_title(title, fontsize=8)
    ax.set_xlabel("y (mm)", fontsize=7)
    ax.set_ylabel("z (mm)", fontsize=7)
    ax.tick_params(labelsize=6)


def study_orbits(results: list[dict], path: Path, title: str) -> Path:
    """Journal orbits, one row per case, one column per bearing."""
    nb = len(results[0]["names"])
    fig, axes = plt.subplots(
        nb, len(results), figsize=(2.6 * len(results), 2.7 * nb), squeeze=False
    )
    for i, res in enumerate(results):
        for b in range(nb):
            pk = res["summary"]["bearings"][b]["peak_normal_force_N"]
            _orbit_ax(
                axes[b, i],
                res["t"],
                res["journal"][:, b, :],
                res["clearance"][b],
                f"{res['case'].label}\n{res['names'][b]}, peak {pk:.0f} N",
            )
    fig.suptitle(title, fontsize=10)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return Path(path)


def study_histories(results: list[dict], path: Path, what: str, title: str) -> Path:
    """Time histories per case (rows): journal z (mm) or contact force Fn (N), both TDBs."""
    fig, axes = plt.subplots(
        len(results), 1, figsize=(8, 1.9 * len(results)), sharex=True, squeeze=False
    )
    for i, res in enumerate(results):
        ax = axes[i, 0]
        for b, name in enumerate(res["names"]):
            if what == "z":
                ax.plot(res["t"], res["journal"][:, b, 1] * 1e3, lw=0.6, label=f"{name} z")
            else:
                ax.plot(res["t"], res["Fn"][:, b], lw=0.6, label=name)
        ax.set_ylabel("z (mm)" if what == "z" else "Fn (N)", fontsize=8)
        ax.set_title(res["case"].label, fontsize=8)
        ax.legend(fontsize=6, loc="upper right")
    axes[-1, 0].set_xlabel("t (s)")
    fig.suptitle(title, fontsize=10)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return Path(path)


def overload_bifurcation(results: list[dict], path: Path) -> Path:
    """Fig. 8 style: every impact peak of each run against the overload label, both TDBs."""
    fig, ax = plt.subplots(figsize=(8, 5))
    marks = ("o", "s")
    for b in range(len(results[0]["names"])):
        for res in results:
            k = int(res["case"].key[1:])
            pk = res["impacts"][b]
            ax.plot(
                np.full(pk.size, k + (b - 0.5) * 0.18),
                pk,
                marks[b],
                ms=1.5,
                alpha=0.35,
                color=f"C{b}",
            )
        ks = [int(r["case"].key[1:]) for r in results]
        mx = [r["summary"]["bearings"][b]["peak_normal_force_N"] for r in results]
        ax.plot(
            ks,
            mx,
            "-",
            marker=marks[b],
            color=f"C{b}",
            lw=1.2,
            ms=4,
            label=f"{results[0]['names'][b]} maximum",
        )
    ax.set_xlabel("paper's overload label k (g); load factor n = 1 + k")
    ax.set_ylabel("impact peaks of Fn (N)")
    ax.set_title("Contact-force peaks against overload (cf. paper Fig. 8)")
    ax.set_xticks(range(-9, 10))
    ax.legend()
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return Path(path)


def whirl_stages(res: dict, path: Path) -> Path:
    """Fig. 10 style: orbit slices over three stages and the whirl-ratio history."""
    t = res["t"]
    T = t[-1]
    stages = ((0.0, T / 10), (T / 10, T / 3), (T / 3, T))
    fig = plt.figure(figsize=(11, 7))
    for b, name in enumerate(res["names"]):
        for i, (t0, t1) in enumerate(stages):
            ax = fig.add_subplot(3, 3, 3 * b + i + 1)
            m = (t >= t0) & (t <= t1)
            _orbit_ax(
                ax,
                t[m],
                res["journal"][m, b, :],
                res["clearance"][b],
                f"{name}: {t0:.2f}–{t1:.2f} s",
            )
    ax = fig.add_subplot(3, 1, 3)
    for b, name in enumerate(res["names"]):
        w = res["summary"]["bearings"][b]["whirl"]
        tc = [0.5 * (x["t_start_s"] + x["t_end_s"]) for x in w]
        ax.step(tc, [x["whirl_ratio"] for x in w], where="mid", label=name)
    ax.axhline(0.0, color="k", lw=0.6)
    ax.set_xlabel("t (s)")
    ax.set_ylabel("whirl ratio (-)\n(<0 backward)")
    ax.legend(fontsize=7)
    fig.suptitle(f"{res['case'].label}: stages of the drop (cf. paper Fig. 10)", fontsize=10)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return Path(path)


def peaks_bar(results: list[dict], paper: dict[str, float], path: Path) -> Path:
    """Fig. 13 style: peak contact force per case and bearing, with the paper's values."""
    fig, ax = plt.subplots(figsize=(8, 4.5))
    labels = [r["case"].label for r in results]
    x = np.arange(len(results))
    nb = len(results[0]["names"])
    wbar = 0.8 / (nb + 1)
    for b in range(nb):
        vals = [r["summary"]["bearings"][b]["peak_normal_force_N"] for r in results]
        ax.bar(x + (b - nb / 2) * wbar, vals, wbar, label=f"ours, {results[0]['names'][b]}")
    pv = [paper.get(lab, np.nan) for lab in labels]
    ax.bar(x + (nb / 2) * wbar, pv, wbar, color="0.6", label="paper (max of both TDBs)")
    ax.set_xticks(x)
    ax.set_xticklabels(labels, fontsize=8)
    ax.set_ylabel("peak normal contact force (N)")
    ax.set_title("Peak contact force by case (cf. paper Fig. 13)")
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return Path(path)


def transient_figure(res: dict, path: Path) -> Path:
    """Fig. 11 style: the maneuver input (f_y, w_z) and the contact-force response."""
    fig, axes = plt.subplots(2, 1, figsize=(8, 5.5), sharex=True)
    axes[0].plot(res["profile_t"], res["profile_f"][:, 1] / 9.80665, label="f_y (g)")
    axes[0].plot(res["profile_t"], res["profile_w"][:, 2], label="w_z (rad/s)")
    axes[0].set_ylabel("input")
    axes[0].legend(fontsize=8)
    for b, name in enumerate(res["names"]):
        axes[1].plot(res["t"], res["Fn"][:, b], lw=0.6, label=name)
    axes[1].set_ylabel("Fn (N)")
    axes[1].set_xlabel("t (s)")
    axes[1].legend(fontsize=8)
    title = res["case"].label
    axes[0].set_title(title if "Fig. 11" in title else f"{title} (cf. paper Fig. 11)")
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return Path(path)
