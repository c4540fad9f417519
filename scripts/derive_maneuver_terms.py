"""Derive the maneuver terms of the rotor equations (paper Eq. 8) with sympy, and check the
numeric implementation ``dropsim.maneuver_terms`` against the symbolic result.

Run:  python scripts/derive_maneuver_terms.py [--seed N] [--quiet]
Exit status 0 when every check passes, 1 on any mismatch. The derivation is written out in
docs/maneuver_terms.md; the sections below follow it.

1. Point mass: Lagrange with the full kinematics (casing velocity v_O and gravity g included),
   reduced to the specific force f = a_O - g.
2. Rigid disk: Lagrange with the kinetic energy 1/2 omega^T I omega of the absolute angular
   velocity omega = w + omega_rel (paper Eq. 2), tilts as Euler angles, spin phi as a
   coordinate; spin held by an axial torque tau about the rotor's own axis n so that the spin
   relative to the casing, n . omega_rel, stays Omega. Done for two tilt parameterisations
   (Rz(thz) Ry(thy) Rx(phi) and Ry(thy) Rz(thz) Rx(phi)); the linear equations must agree.
   The paper-style variant (Euler spin rate phi' = Omega, no axial torque) and the free-rotor
   variant (absolute spin conserved, no axial torque) are derived too and their differences
   checked.
3. Inner-ring spin.
4. The point-mass and disk results split into the time functions of DAMPING_TERMS /
   STIFFNESS_TERMS / LOAD_TERMS; no other monomial may appear.
5. Shaft element: each cross-section is the disk of 2. per unit length, mapped to the nodes
   with the Timoshenko shape functions (virtual work, exact); mass, rotary inertia and
   gyroscopic matrices are checked against the standard Timoshenko element.
6. Everything compared with the numeric module for random inputs.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import numpy as np
import sympy as sp

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "src"))

from dropsim import maneuver_terms as mt  # noqa: E402

# ----------------------------------------------------------------------------- symbols
Om = sp.Symbol("Omega", real=True)
wx, wy, wz = sp.symbols("w_x w_y w_z", real=True)
wdx, wdy, wdz = sp.symbols("wdot_x wdot_y wdot_z", real=True)
fx, fy, fz = sp.symbols("f_x f_y f_z", real=True)
m, Id, Ip, x = sp.symbols("m I_d I_p x", real=True)
W = sp.Matrix([wx, wy, wz])
WD = sp.Matrix([wdx, wdy, wdz])
FF = sp.Matrix([fx, fy, fz])

# DOFs and their rates (node order [y, z, thy, thz])
y, z, thy, thz, phi = sp.symbols("y z theta_y theta_z phi", real=True)
yd, zd, thyd, thzd, phid = sp.symbols("yd zd theta_yd theta_zd phid", real=True)
ydd, zdd, thydd, thzdd, phidd = sp.symbols("ydd zdd theta_ydd theta_zdd phidd", real=True)
Q = [y, z, thy, thz]
QD = [yd, zd, thyd, thzd]
QDD = [ydd, zdd, thydd, thzdd]

# casing translation (only for section 1): velocity of O_B in B and its rate, gravity in B
vO = sp.Matrix(sp.symbols("vO_x vO_y vO_z", real=True))
vOd = sp.Matrix(sp.symbols("vOd_x vOd_y vOd_z", real=True))
gB = sp.Matrix(sp.symbols("g_x g_y g_z", real=True))

# time derivative by the chain rule over every time-dependent symbol
_DT = {
    y: yd, z: zd, thy: thyd, thz: thzd, phi: phid,
    yd: ydd, zd: zdd, thyd: thydd, thzd: thzdd, phid: phidd,
    wx: wdx, wy: wdy, wz: wdz,
    **{vO[i]: vOd[i] for i in range(3)},
}  # fmt: skip


def ddt(e: sp.Expr) -> sp.Expr:
    return sum(sp.diff(e, s) * d for s, d in _DT.items())


def lagrange(T: sp.Expr, V: sp.Expr, q: sp.Symbol, qd: sp.Symbol) -> sp.Expr:
    """d/dt dL/dq' - dL/dq with L = T - V (= generalised applied force)."""
    L = T - V
    return ddt(sp.diff(L, qd)) - sp.diff(L, q)


def Rx(a):
    return sp.Matrix([[1, 0, 0], [0, sp.cos(a), -sp.sin(a)], [0, sp.sin(a), sp.cos(a)]])


def Ry(a):
    return sp.Matrix([[sp.cos(a), 0, sp.sin(a)], [0, 1, 0], [-sp.sin(a), 0, sp.cos(a)]])


def Rz(a):
    return sp.Matrix([[sp.cos(a), -sp.sin(a), 0], [sp.sin(a), sp.cos(a), 0], [0, 0, 1]])


FAILURES: list[str] = []
VERBOSE = True


def check(ok: bool, what: str) -> None:
    if VERBOSE or not ok:
        print(("  ok   " if ok else "  FAIL ") + what)
    if not ok:
        FAILURES.append(what)


def is_zero(e) -> bool:
    if isinstance(e, sp.MatrixBase):
        return all(sp.simplify(v) == 0 for v in e)
    return sp.simplify(e) == 0


def linearise(E: list[sp.Expr], q, qd, qdd):
    """Value at rest (-> load) and Jacobians (-> M, C, K) of equations E at q = q' = q'' = 0."""
    z0 = {s: 0 for s in (*q, *qd, *qdd)}
    E0 = sp.Matrix([sp.expand(sp.simplify(e.subs(z0))) for e in E])

    def jac(vs):
        return sp.Matrix([[sp.expand(sp.simplify(sp.diff(e, v).subs(z0))) for v in vs] for e in E])

    return jac(qdd), jac(qd), jac(q), -E0


# ============================================================ 1. point mass
def derive_point_mass():
    print("1. point mass m at r = (x, y, z), v = (0, y', z')")
    r = sp.Matrix([x, y, z])
    rd = sp.Matrix([0, yd, zd])
    v_abs = vO + rd + W.cross(r)  # absolute velocity, B components
    T = m / 2 * v_abs.dot(v_abs)
    V = -m * gB.dot(r)  # gravity potential (O_B's own height is no DOF)
    # a_O = vO' + w x vO (B components) and f = a_O - g
    a_sub = {vOd[i]: (FF + gB - W.cross(vO))[i] for i in range(3)}
    E = [sp.expand(lagrange(T, V, q, qd).subs(a_sub)) for q, qd in ((y, yd), (z, zd))]
    rdd = sp.Matrix([0, ydd, zdd])
    newton = m * (rdd + FF + WD.cross(r) + W.cross(W.cross(r)) + 2 * W.cross(rd))
    check(
        is_zero(sp.Matrix(E) - newton[1:, :]),
        "Lagrange (with v_O, g) == m (r'' + f + w' x r + w x (w x r) + 2 w x v), y and z rows",
    )
    return linearise(E, [y, z], [yd, zd], [ydd, zdd])


# ============================================================ 2. rigid disk
S_ABS = sp.Symbol("S", real=True)  # absolute spin of a free rotor (variant "free")


def derive_disk(tilt: str, spin: str = "relative"):
    """Tilt equations [thy, thz] of an axisymmetric rigid body (Id, Ip) whose centre is the
    node. tilt: 'zy' -> R = Rz(thz) Ry(thy) Rx(phi); 'yz' -> R = Ry(thy) Rz(thz) Rx(phi).
    spin: 'relative' (ours): n . omega_rel = Omega held by an axial torque about n;
    'euler' (paper-style): Euler spin rate phi' = Omega, no axial torque;
    'free': no axial torque, absolute spin n . omega = S conserved."""
    Rt = Rz(thz) * Ry(thy) if tilt == "zy" else Ry(thy) * Rz(thz)
    R = Rt * Rx(phi)
    Wx = sp.simplify(R.applyfunc(ddt) * R.T)  # [omega_rel]x in B
    w_rel = sp.Matrix([Wx[2, 1], Wx[0, 2], Wx[1, 0]])
    I_B = sp.simplify(R * sp.diag(Ip, Id, Id) * R.T)  # independent of phi (axisymmetric)
    n = Rt[:, 0]  # rotor axis; slopes n_y/n_x = thz, n_z/n_x = -thy to first order
    omega = W + w_rel  # absolute angular velocity (paper Eq. 2, here in B components)
    T = sp.expand((omega.T * I_B * omega)[0] / 2)
    assert sp.diff(T, phi) == 0 or sp.simplify(sp.diff(T, phi)) == 0
    s_rel = sp.simplify(n.dot(w_rel))  # spin rate about the own axis relative to the casing
    E = []
    for q, qd in ((thy, thyd), (thz, thzd)):
        e = lagrange(T, 0, q, qd)
        if spin == "relative":
            # axial torque tau n: virtual work tau n . delta(rot) = tau (d s_rel/d q') dq;
            # tau from the phi equation d/dt dT/dphi' = tau.
            tau = ddt(sp.diff(T, phid))
            e = e - tau * sp.diff(s_rel, qd)
        E.append(e)
    if spin == "relative":
        phid_sol = sp.solve(sp.Eq(s_rel, Om), phid)[0]  # n . omega_rel = Omega
    elif spin == "euler":
        phid_sol = Om  # paper-style: Euler spin rate phi' = Omega
    else:
        phid_sol = sp.solve(sp.Eq(s_rel + n.dot(W), S_ABS), phid)[0]  # n . omega = S
    phidd_sol = ddt(phid_sol).subs(phidd, 0)
    E = [e.subs(phidd, phidd_sol).subs(phid, phid_sol) for e in E]
    return linearise(E, [thy, thz], [thyd, thzd], [thydd, thzdd]), s_rel


def ring_spin():
    """Inner ring: rotation about x_B only, angle beta relative to the casing."""
    J, beta, betad, betadd = sp.symbols("J beta betad betadd", real=True)
    _DT.update({beta: betad, betad: betadd})
    T = J / 2 * (wx + betad) ** 2
    E = sp.expand(lagrange(T, 0, beta, betad))  # = applied torque T_f - T_res
    _DT.pop(beta)
    _DT.pop(betad)
    check(is_zero(E - J * (betadd + wdx)), "ring: J beta'' = T - J wx' (absolute speed beta' + wx)")
    return sp.expand(-(E - J * betadd)).coeff(wdx) / J  # load per J on the wx' function


# ============================================================ 5. shaft element
L, Phi, x0, xi = sp.symbols("L Phi x_0 xi", positive=True)
rho, A, Ish = sp.symbols("rho A I", positive=True)


def shape_functions():
    d = 1 + Phi
    Nt = sp.Matrix(
        [[
            1 - 3 * xi**2 + 2 * xi**3 + Phi * (1 - xi),
            L * (xi - 2 * xi**2 + xi**3 + Phi * (xi - xi**2) / 2),
            3 * xi**2 - 2 * xi**3 + Phi * xi,
            L * (-(xi**2) + xi**3 + Phi * (-xi + xi**2) / 2),
        ]]
    ) / d  # fmt: skip
    Nr = sp.Matrix(
        [[
            6 * (xi**2 - xi) / L,
            1 - 4 * xi + 3 * xi**2 + Phi * (1 - xi),
            6 * (xi - xi**2) / L,
            -2 * xi + 3 * xi**2 + Phi * xi,
        ]]
    ) / d  # fmt: skip
    return Nt, Nr


def standard_timoshenko():
    """Friswell et al. (2010) Eqs. 5.84-5.86 / Nelson (1980), one plane (w1, psi1, w2, psi2)."""
    d = 1 + Phi
    m1, m2 = 312 + 588 * Phi + 280 * Phi**2, (44 + 77 * Phi + 35 * Phi**2) * L
    m3, m4 = 108 + 252 * Phi + 140 * Phi**2, -(26 + 63 * Phi + 35 * Phi**2) * L
    m5, m6 = (8 + 14 * Phi + 7 * Phi**2) * L**2, -(6 + 14 * Phi + 7 * Phi**2) * L**2
    Mt = (
        rho
        * A
        * L
        / (840 * d**2)
        * sp.Matrix([[m1, m2, m3, m4], [m2, m5, -m4, m6], [m3, -m4, m1, -m2], [m4, m6, -m2, m5]])
    )
    r1, r2 = 36, (3 - 15 * Phi) * L
    r3, r4 = (4 + 5 * Phi + 10 * Phi**2) * L**2, (-1 - 5 * Phi + 5 * Phi**2) * L**2
    Mr = (
        rho
        * Ish
        / (30 * d**2 * L)
        * sp.Matrix([[r1, r2, -r1, r2], [r2, r3, -r2, r4], [-r1, -r2, r1, -r2], [r2, r4, -r2, r3]])
    )
    return Mt, Mr


def plane_maps():
    """Ty, Tz (4x8): (y, thz)-plane and (z, -thy)-plane DOFs from the element DOFs."""
    Ty = sp.zeros(4, 8)
    Tz = sp.zeros(4, 8)
    for row, col in enumerate((0, 3, 4, 7)):
        Ty[row, col] = 1
    for row, (col, sgn) in enumerate(((1, 1), (2, -1), (5, 1), (6, -1))):
        Tz[row, col] = sgn
    return Ty, Tz


def section_B():
    Nt, Nr = shape_functions()
    Ty, Tz = plane_maps()
    return sp.Matrix.vstack(Nt * Ty, Nt * Tz, -Nr * Tz, Nr * Ty), Nt, Nr, Ty, Tz


def element_integral(B, X):
    """int_0^L B^T X(x0 + L xi) B ds for a section matrix (4x4) or vector (4x1)."""
    if X.shape[1] == 1:
        integrand = B.T * X
    else:
        integrand = B.T * X * B
    return integrand.applyfunc(lambda e: sp.factor(sp.integrate(sp.expand(e * L), (xi, 0, 1))))


# ============================================================ 4. term basis
GENS = (Om, wx, wy, wz, wdx, wdy, wdz, fx, fy, fz)
DAMP_FUNCS = {"wx": wx}
STIFF_FUNCS = {
    "wx_dot": wdx, "Omega_wx": Om * wx, "wx2": wx**2, "wy2": wy**2, "wz2": wz**2,
    "wywz": wy * wz,
}  # fmt: skip
LOAD_FUNCS = {
    "fy": fy, "fz": fz, "wy_dot": wdy, "wz_dot": wdz, "wxwy": wx * wy, "wxwz": wx * wz,
    "Omega_wy": Om * wy, "Omega_wz": Om * wz, "wx_dot": wdx,
}  # fmt: skip


def split(X: sp.Matrix, funcs: dict, fixed: dict | None = None):
    """X = sum_k funcs[k] * X_k (+ fixed-base parts); returns {name: X_k}. Fails when a
    monomial outside the basis remains."""
    allf = dict(funcs)
    allf.update(fixed or {})
    parts = {}
    rest = X
    for name, fn in allf.items():
        Xk = X.applyfunc(lambda e, fn=fn: sp.Poly(e, *GENS).coeff_monomial(fn))
        parts[name] = Xk
        rest = rest - fn * Xk
    leftover = rest.applyfunc(sp.expand)
    check(leftover == sp.zeros(*X.shape), f"no terms outside the basis {tuple(allf)}")
    return parts


def derive_all():
    Mp, Cp, Kp, Fp = derive_point_mass()
    check(is_zero(Mp - m * sp.eye(2)), "point mass: mass m I")

    print("2. rigid disk (axial torque keeps n . omega_rel = Omega)")
    (Mzy, Czy, Kzy, Fzy), s_zy = derive_disk("zy")
    (Myz, Cyz, Kyz, Fyz), s_yz = derive_disk("yz")
    print(f"     spin rate relative to casing: Rz Ry: {s_zy};  Ry Rz: {s_yz}")
    check(
        all(is_zero(a - b) for a, b in ((Mzy, Myz), (Czy, Cyz), (Kzy, Kyz), (Fzy, Fyz))),
        "linear tilt equations identical for Rz(thz)Ry(thy) and Ry(thy)Rz(thz)",
    )
    (_, Cp1, Kp1, Fp1), _ = derive_disk("zy", spin="euler")
    (_, Cp2, Kp2, Fp2), _ = derive_disk("yz", spin="euler")
    print("     paper-style phi' = Omega (no axial torque) minus ours, K:")
    print(f"       Rz Ry: {list(sp.simplify(Kp1 - Kzy))}")
    print(f"       Ry Rz: {list(sp.simplify(Kp2 - Kzy))}")
    check(
        is_zero(Cp1 - Czy) and is_zero(Fp1 - Fzy) and is_zero(Cp2 - Czy) and is_zero(Fp2 - Fzy),
        "paper-style variant differs from ours in the wx' stiffness only",
    )
    (_, Cf, Kf, Ff), _ = derive_disk("zy", spin="free")
    at_S = {Om: S_ABS - wx}
    dK_free = sp.simplify(Kf - Kzy.subs(at_S))
    print(f"     free rotor (absolute spin S = Omega + wx kept) minus ours, K: {list(dK_free)}")
    check(
        is_zero(Cf - Czy.subs(at_S))
        and is_zero(Ff - Fzy.subs(at_S))
        and is_zero(dK_free - Ip * sp.Matrix([[wz**2, -wy * wz], [-wy * wz, wy**2]])),
        "free-spin variant differs by Ip [[wz^2, -wy wz], [-wy wz, wy^2]] tilt stiffness only",
    )
    check(is_zero(Mzy - sp.diag(Id, Id)), "tilt mass diag(Id, Id)")
    G_rotor = Ip * sp.Matrix([[0, 1], [-1, 0]])
    check(
        is_zero(Czy.subs({wx: 0}) - Om * G_rotor),
        "fixed-base gyroscopics Omega Ip [[0,1],[-1,0]] on [thy, thz] (rotor code convention)",
    )

    # disk = point translation + tilt (its centre of mass is the node: no coupling)
    Md = sp.diag(Mp, Mzy)
    Cd = sp.diag(Cp, Czy)
    Kd = sp.diag(Kp, Kzy)
    Fd = sp.Matrix.vstack(Fp, Fzy)

    print("3. inner-ring spin")
    ring = ring_spin()

    print("4. split into the time functions (point mass, disk)")
    sym = {}
    for label, (C_, K_, F_) in {"point": (Cp, Kp, Fp), "disk": (Cd, Kd, Fd)}.items():
        fixedC = {"Omega G": Om} if label == "disk" else {}
        sym[label] = (
            split(C_, DAMP_FUNCS, fixedC),
            split(K_, STIFF_FUNCS),
            split(F_, LOAD_FUNCS),
        )

    print("5. shaft element (sections = disks of rho A, rho I, 2 rho I per length)")
    B, Nt, Nr, Ty, Tz = section_B()
    sec = {m: rho * A, Id: rho * Ish, Ip: 2 * rho * Ish, x: x0 + L * xi}
    Me = element_integral(B, Md.subs(sec))
    Mt_std, Mr_std = standard_timoshenko()
    Mt_der = (Nt.T * Nt).applyfunc(lambda e: sp.integrate(sp.expand(rho * A * e * L), (xi, 0, 1)))
    Mr_der = (Nr.T * Nr).applyfunc(lambda e: sp.integrate(sp.expand(rho * Ish * e * L), (xi, 0, 1)))
    check(is_zero(Mt_der - Mt_std), "rho A int Nt^T Nt ds == standard Timoshenko mass (840)")
    check(is_zero(Mr_der - Mr_std), "rho I int Nr^T Nr ds == standard rotary inertia (30)")
    Mpl = Mt_std + Mr_std
    check(
        is_zero(Me - (Ty.T * Mpl * Ty + Tz.T * Mpl * Tz)),
        "element mass == Ty^T (Mt + Mr) Ty + Tz^T (Mt + Mr) Tz",
    )
    sym_shaft_C = {k: element_integral(B, v.subs(sec)) for k, v in sym["disk"][0].items()}
    G_std = Ty.T * (2 * Mr_std) * Tz - Tz.T * (2 * Mr_std) * Ty
    check(
        is_zero(sym_shaft_C["Omega G"] - G_std),
        "element gyroscopics == Ty^T 2Mr Tz - Tz^T 2Mr Ty (rotor code convention)",
    )
    sym["shaft"] = (
        sym_shaft_C,
        {k: element_integral(B, v.subs(sec)) for k, v in sym["disk"][1].items()},
        {k: element_integral(B, v.subs(sec)) for k, v in sym["disk"][2].items()},
    )
    # rigid-body fields are reproduced exactly by the interpolation
    c0, c1 = sp.symbols("c0 c1")
    qy = sp.Matrix([c0 + c1 * x0, c1, c0 + c1 * (x0 + L), c1])
    check(
        is_zero(Nt * qy - sp.Matrix([c0 + c1 * (x0 + L * xi)]))
        and is_zero(Nr * qy - sp.Matrix([c1])),
        "shape functions reproduce rigid translation and rotation",
    )
    return sym, ring


# ============================================================ 6. numeric comparison
def compare_numeric(sym, ring, seed: int, trials: int = 4) -> None:
    print("6. numeric module vs symbolic, random inputs")
    rng = np.random.default_rng(seed)
    names = (mt.DAMPING_TERMS, mt.STIFFNESS_TERMS, mt.LOAD_TERMS)
    check(tuple(DAMP_FUNCS) == mt.DAMPING_TERMS, f"DAMPING_TERMS == {tuple(DAMP_FUNCS)}")
    check(tuple(STIFF_FUNCS) == mt.STIFFNESS_TERMS, f"STIFFNESS_TERMS == {tuple(STIFF_FUNCS)}")
    check(tuple(LOAD_FUNCS) == mt.LOAD_TERMS, f"LOAD_TERMS == {tuple(LOAD_FUNCS)}")
    lam = {}
    params = (m, Id, Ip, x, rho, A, Ish, L, x0, Phi)
    for label, groups in sym.items():
        lam[label] = [{k: sp.lambdify(params, v, "numpy") for k, v in g.items()} for g in groups]
    worst = 0.0
    for _ in range(trials):
        pm = rng.uniform(0.1, 20.0)
        pId, pIp = rng.uniform(0.01, 0.5, size=2)
        px, px0 = rng.uniform(-0.4, 0.4, size=2)
        prho, pA, pI = rng.uniform(1e3, 1e4), rng.uniform(1e-4, 3e-3), rng.uniform(1e-8, 1e-6)
        pL, pPhi = rng.uniform(0.02, 0.12), rng.uniform(0.0, 0.5)
        args = (pm, pId, pIp, px, prho, pA, pI, pL, px0, pPhi)
        num = {
            "point": mt.point_mass_terms(pm, px),
            "disk": mt.disk_terms(pm, pId, pIp, px),
            "shaft": mt.shaft_element_terms(prho, pA, pI, pL, px0, pPhi),
        }
        for label, et in num.items():
            for arr, g, nm in zip((et.C, et.K, et.F), lam[label], names, strict=True):
                for k, name in enumerate(nm):
                    ref = np.asarray(g[name](*args), dtype=float).reshape(arr[k].shape)
                    scale = max(1e-30, np.abs(ref).max(), np.abs(arr[k]).max())
                    worst = max(worst, np.abs(arr[k] - ref).max() / scale)
                    if not np.allclose(arr[k], ref, rtol=1e-10, atol=1e-12 * scale):
                        check(False, f"{label} {name}: numeric != symbolic")
            if label == "shaft":
                Mref = np.asarray(
                    sp.lambdify(params, _shaft_mass_sym(), "numpy")(*args), dtype=float
                )
                ok = np.allclose(mt.shaft_mass_matrix(prho, pA, pI, pL, pPhi), Mref, rtol=1e-10)
                if not ok:
                    check(False, "shaft_mass_matrix numeric != symbolic")
        # time functions
        n = 5
        Omv = rng.uniform(-2e3, 2e3)
        wv, wdv, fv = (rng.normal(size=(n, 3)) * sc for sc in (3.0, 30.0, 30.0))
        c, s, p = mt.coefficients(Omv, wv, wdv, fv)
        for i in range(n):
            sub = dict(zip(GENS, (Omv, *wv[i], *wdv[i], *fv[i]), strict=True))
            for arr, funcs in ((c, DAMP_FUNCS), (s, STIFF_FUNCS), (p, LOAD_FUNCS)):
                ref = np.array([float(fn.subs(sub)) for fn in funcs.values()])
                if not np.allclose(arr[i], ref, rtol=1e-12):
                    check(False, "coefficients() != basis functions")
        ring_ok = np.allclose(
            mt.ring_spin_load_terms(2.5),
            [2.5 * float(ring) if k == "wx_dot" else 0.0 for k in mt.LOAD_TERMS],
        )
        if not ring_ok:
            check(False, "ring_spin_load_terms != -J on wx_dot")
    check(
        not FAILURES,
        f"numeric == symbolic over {trials} random parameter sets "
        f"(worst relative difference {worst:.1e})",
    )


_SHAFT_M = None


def _shaft_mass_sym():
    global _SHAFT_M
    if _SHAFT_M is None:
        Mt_std, Mr_std = standard_timoshenko()
        Ty, Tz = plane_maps()
        _SHAFT_M = Ty.T * (Mt_std + Mr_std) * Ty + Tz.T * (Mt_std + Mr_std) * Tz
    return _SHAFT_M


def print_result(sym) -> None:
    print("\nResult (left-hand side C_k, K_j; right-hand side F_l), disk DOFs [y, z, thy, thz]:")
    C, K, F = sym["disk"]
    for name, X in C.items():
        print(f"  C[{name}] = {X.tolist()}")
    for name, X in K.items():
        print(f"  K[{name}] = {X.tolist()}")
    for name, X in F.items():
        print(f"  F[{name}] = {list(X)}")


def main(argv=None) -> int:
    global VERBOSE
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--quiet", action="store_true")
    a = ap.parse_args(argv)
    VERBOSE = not a.quiet
    sym, ring = derive_all()
    if VERBOSE:
        print_result(sym)
    compare_numeric(sym, ring, a.seed)
    if FAILURES:
        print(f"\n{len(FAILURES)} check(s) FAILED")
        return 1
    print("\nall checks passed")
    return 0


if __name__ == "__main__":
    sys.exit(main())
