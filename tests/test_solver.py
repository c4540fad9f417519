"""HHT-alpha integrator against closed-form results on a linear single-DOF oscillator, and
solver-level invariants of the drop (initial orbit, free fall, error reporting).

Sources: Hilber, Hughes & Taylor, Earthquake Eng. Struct. Dyn. 5 (1977): second-order
accurate for alpha in [-1/3, 0]; spectral radius at infinite frequency (1 + alpha)/(1 - alpha);
alpha = 0 is the trapezoidal rule, which conserves the energy of an undamped linear system.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from dropsim.errors import ConvergenceError
from dropsim.solver import integrate, simulate
from tests.test_maneuver_iteration import synthetic_profile


def sdof(omega, dt, n_steps, alpha, u0=1.0, v0=0.0, zeta=0.0):
    M = np.array([[1.0]])
    K = np.array([[omega**2]])
    C = np.array([[2 * zeta * omega]])
    Fb = np.zeros((2, 1))  # only the two (zero) unbalance rows
    grid = np.zeros((n_steps + 1, 0))
    raw = integrate(
        M,
        C,
        K,
        Fb,
        grid,
        np.zeros(0, np.int64),
        np.zeros((0, 11)),
        np.array([u0]),
        np.array([v0]),
        dt=dt,
        n_steps=n_steps,
        alpha=alpha,
    )
    return raw.t, raw.u[:, 0], raw.v[:, 0]


@pytest.mark.parametrize("alpha", [0.0, -0.05, -0.3])
def test_hht_second_order_convergence(alpha):
    omega = 2 * math.pi
    errs = []
    for dt in (1e-2, 5e-3, 2.5e-3):
        n = int(round(1.3 / dt))
        t, u, _ = sdof(omega, dt, n, alpha)
        errs.append(np.max(np.abs(u - np.cos(omega * t))))
    orders = np.log2(np.array(errs[:-1]) / np.array(errs[1:]))
    assert np.all(np.abs(orders - 2.0) < 0.15), f"observed orders {orders} (HHT is 2nd order)"


@pytest.mark.parametrize("alpha", [-0.05, -0.1, -1.0 / 3.0])
def test_hht_spectral_radius_at_high_frequency(alpha):
    # omega dt = 1e4: the amplitude ratio per step tends to (1 + alpha)/(1 - alpha)
    t, u, _ = sdof(1e7, 1e-3, 400, alpha)
    rho = (abs(u[400]) / abs(u[200])) ** (1.0 / 200)
    expected = (1 + alpha) / (1 - alpha)
    assert rho == pytest.approx(expected, rel=0.01), f"rho_inf {rho:.4f} vs {expected:.4f}"


def test_hht_alpha_zero_conserves_energy_of_undamped_system():
    omega = 2 * math.pi * 10
    t, u, v = sdof(omega, 1e-3, 20000, 0.0, u0=0.3, v0=2.0)
    energy = 0.5 * v**2 + 0.5 * omega**2 * u**2
    assert np.ptp(energy) / energy[0] < 1e-9, "trapezoidal rule: exact energy conservation"


def test_hht_negative_alpha_dissipates_only_slightly_at_low_frequency():
    omega = 2 * math.pi
    t, u, v = sdof(omega, 1e-3, 5000, -0.05)
    energy = 0.5 * v**2 + 0.5 * omega**2 * u**2
    # algorithmic damping ratio ~ -alpha (omega dt)^2 / 2 per rad: tiny at 1000 steps/period
    assert 0.0 < 1 - energy[-1] / energy[0] < 1e-3


def test_free_orbit_start_keeps_mass_centre_still_in_weightlessness(baseline):
    """The released rotor is on its unbalance orbit, so its true mass centre
    (geometric centre of mass + unbalance offset) does not drift before first contact."""
    from dropsim.maneuver import ManeuverProfile

    for state, bound in (("free_orbit", 2e-9), ("rest", None)):
        p = baseline.replace(
            **{"solver.duration_s": 0.01, "initial.state": state, "solver.decimation": 1}
        )
        prof = ManeuverProfile.fixed_base(0.0, p.load.gravity_m_s2, p.solver.duration_s)
        r = simulate(p, prof)
        s = r.system
        M = s.M[: s.n_rotor, : s.n_rotor]
        m = s.rotor.total_mass
        spin = p.rotor.speed_rad_s
        cmy, cmz = [], []
        for k, t in enumerate(r.t):
            uk = r.u[k, : s.n_rotor]
            ub = math.cos(spin * t) * s.unbalance_cos + math.sin(spin * t) * s.unbalance_sin
            cmy.append(
                (s.rotor.translation("y") @ M @ uk + ub[: s.n_rotor] @ s.rotor.translation("y")) / m
            )
            cmz.append(
                (s.rotor.translation("z") @ M @ uk + ub[: s.n_rotor] @ s.rotor.translation("z")) / m
            )
        drift = math.hypot(cmy[-1] - cmy[0], cmz[-1] - cmz[0])
        assert r.first_contact_step.max() < 0
        if bound is not None:
            assert drift < bound, f"mass centre drift {drift:.2e} m from the orbit start"
        else:
            # from rest the mass centre moves off at Omega * sum(m e) / m_total (~5 mm/s)
            me = sum(
                d.eccentricity_mm * 1e-3 * mass
                for d, mass in zip(p.rotor.disks, s.rotor.disk_mass, strict=True)
            )
            v_expect = spin * me / m
            assert drift == pytest.approx(v_expect * p.solver.duration_s, rel=0.05)


def test_free_fall_until_first_contact(baseline):
    """Under 1 g the journal falls as g t^2 / 2 and first touches at sqrt(2 c / g)
    (plus the small unbalance orbit and ring sag)."""
    p = baseline.replace(**{"solver.duration_s": 0.012})
    r = simulate(p)
    c = p.bearings[0].clearance_mm * 1e-3
    t_hit = math.sqrt(2 * c / p.load.gravity_m_s2)
    for b in range(2):
        tc = r.first_contact_step[b] * p.solver.dt_s
        assert tc == pytest.approx(t_hit, rel=0.03), f"first contact {tc:.5f} s vs {t_hit:.5f} s"


def test_solver_trouble_is_reported_not_written(baseline):
    """A penetration limit below what the impact needs must raise ConvergenceError with t."""
    p = baseline.replace(**{"solver.duration_s": 0.012, "solver.max_penetration_m": 1e-7})
    with pytest.raises(ConvergenceError) as exc:
        simulate(p)
    assert "penetration" in str(exc.value) and exc.value.t > 0.007


def test_time_varying_maneuver_terms_keep_second_order():
    """Time-varying Coriolis and stiffness terms (the g(u, v) iteration inside the step):
    HHT stays second-order accurate against a tight Runge-Kutta reference on
    u'' + 2 w(t) J u' + (k + w(t)^2) u = (0, -g), w(t) = 3 + 40 t, J = [[0, -1], [1, 0]]."""
    from scipy.integrate import solve_ivp

    k, g, T = 400.0, 9.81e-5, 0.2  # response ~0.25 um, like a rotor inside its clearance
    J = np.array([[0.0, -1.0], [1.0, 0.0]])

    def w(t):
        return 3.0 + 40.0 * t

    def rhs(t, y):
        u, v = y[:2], y[2:]
        a = np.array([0.0, -g]) - 2 * w(t) * J @ v - (k + w(t) ** 2) * u
        return np.concatenate([v, a])

    ref = solve_ivp(
        rhs, (0, T), [0, 0, 0, 0], method="DOP853", rtol=1e-12, atol=1e-14, dense_output=True
    )
    errs = []
    for dt in (2e-3, 1e-3, 5e-4):
        n = int(round(T / dt))
        t = np.arange(n + 1) * dt
        Fb = np.vstack([[0.0, -g], np.zeros((2, 2))])
        raw = integrate(
            np.eye(2),
            np.zeros((2, 2)),
            k * np.eye(2),
            Fb,
            np.ones((n + 1, 1)),
            np.zeros(0, np.int64),
            np.zeros((0, 11)),
            np.zeros(2),
            np.zeros(2),
            dt=dt,
            n_steps=n,
            alpha=-0.05,
            Cm=np.array([2 * J]),
            Km=np.array([np.eye(2)]),
            gridC=w(t)[:, None],
            gridK=(w(t) ** 2)[:, None],
        )
        errs.append(np.abs(raw.u - ref.sol(raw.t).T[:, :2]).max())
    orders = np.log2(np.array(errs[:-1]) / np.array(errs[1:]))
    assert np.all(orders > 1.85), f"observed orders {orders}, errors {errs}"


def test_window_peaks_survive_chunk_boundaries(baseline):
    """Decimation never drops a contact peak, whatever the chunking."""
    p = baseline.replace(**{"solver.duration_s": 0.012, "solver.decimation": 30})
    r = simulate(p, chunk_steps=7)
    np.testing.assert_allclose(r.Fn_window_peak.max(axis=0), r.peaks[:, 0], rtol=1e-12)


# --------------------------------------------------------------------- the landed solver
# Reference numbers of the solver as landed before the kernel rework (commit tagged
# ``landed-stop6``, 904ac15), obtained by running that commit from a git worktree:
# simulate(load_params().replace(solver.duration_s=0.012)) on the fixed base, and on the
# synthetic maneuver of tests/test_maneuver_iteration.py (same expressions). Per bearing:
# peak Fn (N), its time (s), peak penetration (m), contact steps, first contact step; at
# 12 ms: journal y, z and inner ring y, z (m), ring speed (rad/s).
LANDED = {
    "fixed base": dict(
        Fn=(1349.7262739704843, 1384.4756771394636),
        t_Fn=(0.00786, 0.00786),
        delta=(4.326542774993596e-06, 4.424187281300274e-06),
        contact_steps=(139, 140),
        first_contact=(712, 711),
        u=(
            (-0.00010445074850954553, -9.334799910328841e-05,
             2.365578301843346e-14, -6.407901516022429e-09),
            (-0.00010663964219526334, -8.948134293369942e-05,
             4.2591884560012505e-13, -7.543497798314064e-09),
        ),
        ring_speed=(264.7481050196054, 208.1485993684434),
    ),
    "time-varying": dict(
        Fn=(1829.0736834032593, 2822.882616427662),
        t_Fn=(0.0063100000000000005, 0.0068200000000000005),
        delta=(5.672469067038652e-06, 8.275327210490065e-06),
        contact_steps=(200, 218),
        first_contact=(592, 635),
        u=(
            (-0.00019589395701229316, -0.00010769749091417577,
             1.6093589930667237e-09, 7.089528386922175e-09),
            (-4.9422897614430526e-05, 0.00019763478258081474,
             -1.3433215232653553e-08, -1.8850665371010576e-08),
        ),
        ring_speed=(502.25562342931033, 527.5346173248922),
    ),
}  # fmt: skip


def _assert_matches(r, ref: dict) -> None:
    """Per bearing peak Fn to 1e-7 relative, its time to 1e-12 s, penetration and the final
    journal and ring displacements to 1e-10 m, contact counts exactly, final ring speeds to
    1e-7 relative."""
    S = r.system.contact_dofs
    np.testing.assert_allclose(r.peaks[:, 0], ref["Fn"], rtol=1e-7)
    np.testing.assert_allclose(r.peaks[:, 1], ref["t_Fn"], rtol=0, atol=1e-12)
    np.testing.assert_allclose(r.peaks[:, 2], ref["delta"], rtol=0, atol=1e-10)
    assert r.contact_steps.tolist() == list(ref["contact_steps"])
    assert r.first_contact_step.tolist() == list(ref["first_contact"])
    np.testing.assert_allclose(r.u[-1][S[:, :4]], ref["u"], rtol=0, atol=1e-10)
    np.testing.assert_allclose(r.v[-1][S[:, 4]], ref["ring_speed"], rtol=1e-7)


@pytest.mark.parametrize("case", sorted(LANDED))
def test_results_match_the_landed_solver(baseline, case):
    """Same discrete equations, different order of operations (acceleration form, banded
    products) and Newton start: agreement at the Newton tolerance (1e-12 m) level, far
    below the HHT truncation error at dt (~0.04 % of peak Fn, ~30 nm; benchmarks/README.md):
    peak Fn to 1e-7 relative, displacements to 1e-10 m (100 x the Newton tolerance, after
    1200 steps), ring speeds to 1e-7 relative."""
    ref = LANDED[case]
    p = baseline.replace(**{"solver.duration_s": 0.012})
    prof = synthetic_profile(0.012) if case == "time-varying" else None
    r = simulate(p, prof)
    assert r.t[-1] == pytest.approx(0.012, abs=1e-15)
    _assert_matches(r, ref)


# The whole event (levitated on the AMBs under the synthetic maneuver, power loss at 2 ms,
# coast-down: AMB currents, free spin, energy ledger), 20 ms, as computed by the solver at
# commit f443292 (before the speed work of that last event rows; not an independent
# result: it guards those changes against changing the answer). Per bearing: peak Fn (N),
# its time (s), peak penetration (m), contact steps, first contact step; at 20 ms: journal
# y, z and inner ring y, z (m), ring speed (rad/s); rotor speed (rad/s); friction heat (J).
EVENT_REF = dict(
    Fn=(2059.1857611244004, 2438.115813344023),
    t_Fn=(0.00713, 0.00886),
    delta=(6.30186051511658e-06, 7.272907027904994e-06),
    contact_steps=(429, 414),
    first_contact=(671, 853),
    u=(
        (-0.00020511144399522048, -0.000154828037664077,
         -3.1904478230805727e-06, -3.616459553339582e-06),
        (-9.423198701604336e-05, -0.0002217713608492941,
         -1.2934556924462423e-08, -5.4488874568495935e-08),
    ),
    ring_speed=(1110.7866473282147, 731.5411862517226),
    rotor_speed=1884.2597337755335,
    friction_J=(22.744534428364215, 25.697554469197076),
)  # fmt: skip


def test_event_results_match_the_solver_before_its_speed_work(baseline):
    """The event path (AMBs, power loss, free spin, ledger) against the numbers above, to the
    tolerances of the landed-solver test: peak Fn to 1e-7 relative, displacements to
    1e-10 m, ring and rotor speeds and heat to 1e-7 relative."""
    from dropsim.event import EventOptions

    ref = EVENT_REF
    p = baseline.replace(**{"solver.duration_s": 0.02})
    ev = EventOptions(amb=True, fail_at_s=0.002, coast_down=True)
    r = simulate(p, synthetic_profile(0.02), event=ev)
    _assert_matches(r, ref)
    assert r.event["rotor_speed"]["final_rad_s"] == pytest.approx(ref["rotor_speed"], rel=1e-7)
    heat = [b["friction_J"] for b in r.event["energy"]["bearings"]]
    np.testing.assert_allclose(heat, ref["friction_J"], rtol=1e-7)


# --------------------------------------------------------------------- streaming, errors
def test_history_streams_to_a_sink_in_chunks(baseline):
    """integrate hands every chunk's stored rows to the sink as they are computed; with
    keep_history=False the result keeps only the first and last rows (bounded memory)."""
    p = baseline.replace(**{"solver.duration_s": 0.01, "solver.decimation": 3})
    full = simulate(p, chunk_steps=97)
    chunks = []
    lean = simulate(p, chunk_steps=97, sink=chunks.append, keep_history=False)
    assert len(chunks) == 1 + math.ceil(p.solver.n_steps / 97)  # the t = 0 row first
    t = np.concatenate([c.t for c in chunks])
    np.testing.assert_array_equal(t, full.t)
    np.testing.assert_array_equal(np.vstack([c.u for c in chunks]), full.u)
    np.testing.assert_array_equal(np.vstack([c.v for c in chunks]), full.v)
    rows = np.concatenate([c.bearing_rows for c in chunks])
    np.testing.assert_array_equal(rows[:, :, 0], full.Fn)
    np.testing.assert_array_equal(rows[:, :, 2], full.delta)
    np.testing.assert_array_equal(rows[:, :, 3], full.Fn_window_peak)
    assert lean.t.tolist() == [0.0, full.t[-1]]
    np.testing.assert_array_equal(lean.u[-1], full.u[-1])
    np.testing.assert_array_equal(lean.peaks, full.peaks)


def test_contact_newton_and_maneuver_iteration_fail_with_their_own_message(baseline):
    # contact Newton: one iteration cannot settle an impact
    p = baseline.replace(**{"solver.duration_s": 0.009, "solver.newton_max_iterations": 1})
    with pytest.raises(ConvergenceError) as exc:
        simulate(p)
    assert "contact DOFs" in str(exc.value) and exc.value.t > 0.007
    # maneuver iteration: a strongly time-varying term that one pass cannot settle
    J = np.array([[0.0, -1.0], [1.0, 0.0]])
    n = 400
    t = np.arange(n + 1) * 1e-3
    with pytest.raises(ConvergenceError) as exc:
        integrate(
            np.eye(2),
            np.zeros((2, 2)),
            400.0 * np.eye(2),
            np.vstack([[0.0, -1.0], np.zeros((2, 2))]),
            np.ones((n + 1, 1)),
            np.zeros(0, np.int64),
            np.zeros((0, 11)),
            np.zeros(2),
            np.zeros(2),
            dt=1e-3,
            n_steps=n,
            alpha=-0.05,
            maxit=1,
            Cm=np.array([2 * J]),
            gridC=(3.0 + 4e3 * t)[:, None],
            drift_tol=1.0,
        )
    assert "maneuver terms" in str(exc.value)
