"""Numba kernels: what the HHT time loop records of its state: the peaks of an accepted
step, the history row of a stored step and the snapshot a retried base step starts from.

History row (``_kernel_layout``: ``N_HISTORY_BEARING``, ``N_HISTORY_AMB``,
``N_HISTORY_HEAT``): t, u, v, per bearing the last accepted Fn, Ft, penetration and the
window-peak Fn since the previous row; with the event columns the rotor speed, per AMB its
forces, coil currents, node and sensor displacements, and per bearing the friction and drag
heat since the previous row. The window accumulators are reset when read.

Conventions as in ``dropsim._kernels``; plain arrays only (the fields of the kernel's named
tuples), inlined into the time loop (``_hht_kernels`` module docstring: why no tuples).
Imports only math, numpy and numba.
"""

from __future__ import annotations

from numba import njit

from ._kernel_cache import lean_loading
from ._kernel_layout import (
    AD_SENSOR_Y,
    AD_SENSOR_Z,
    AD_Y,
    AD_Z,
    CD_RING_ANGLE,
    CNT_G_EPOCH,
    CNT_G_OLD_EPOCH,
    CNT_HIST_ROW,
    HB_DELTA,
    HB_FN,
    HB_FT,
    HB_WINDOW_PEAK,
    HT_DRAG_WIN,
    HT_FRICTION_WIN,
    N_CONTACT_DOF,
    N_HISTORY_AMB,
    N_HISTORY_BEARING,
    N_HISTORY_HEAT,
    N_PEAKS,
    PK_DELTA,
    PK_FN,
    PK_FT,
    PK_RING_SPEED,
    PK_T_FN,
    SS_OMEGA,
    SS_OMEGA_DOT,
    SS_PHASE,
    SS_SAVE_OMEGA,
    SS_SAVE_OMEGA_DOT,
    SS_SAVE_PHASE,
)

lean_loading()  # numba loads the cached kernels without its compiler's refresh


@njit(cache=True, fastmath=False, inline="always")
def record_bearings(t1, outb, S, u, v, peaks, win_peak, last_out):
    """After an accepted step ending at t1 (s): per bearing the peaks (Fn and its time,
    penetration, |Ft|, ring speed of largest magnitude), the window peak Fn, the bearing
    rows ``outb`` kept as the last ones; the ring angles in u re-zeroed."""
    for b in range(outb.shape[0]):
        ia = S[N_CONTACT_DOF * b + CD_RING_ANGLE]
        # ring angles carry no stiffness and no force depends on them: re-zero so the
        # angle keeps full float64 resolution
        u[ia] = 0.0
        Fn = outb[b, HB_FN]
        if Fn > peaks[b, PK_FN]:
            peaks[b, PK_FN] = Fn
            peaks[b, PK_T_FN] = t1
        if outb[b, HB_DELTA] > peaks[b, PK_DELTA]:
            peaks[b, PK_DELTA] = outb[b, HB_DELTA]
        if abs(outb[b, HB_FT]) > peaks[b, PK_FT]:
            peaks[b, PK_FT] = abs(outb[b, HB_FT])
        wr = v[ia]
        if abs(wr) > abs(peaks[b, PK_RING_SPEED]):
            peaks[b, PK_RING_SPEED] = wr
        if Fn > win_peak[b]:
            win_peak[b] = Fn
        for j in range(3):
            last_out[b, j] = outb[b, j]


@njit(cache=True, fastmath=False, inline="always")
def store_row(
    t, hist, counters, u, v, last_out, win_peak, extra, spin_state, spin, sv, amb_out,
    amb_cur, amb_dofs, heat,
):  # fmt: skip
    """Append the row of time t (s) to ``hist`` if it has room (counters[CNT_HIST_ROW]: the
    next row); ``spin``: Omega of a constant-speed run (rad/s)."""
    row = counters[CNT_HIST_ROW]
    if row >= hist.shape[0]:
        return
    n = u.size
    nb = last_out.shape[0]
    na = amb_out.shape[0]
    hist[row, 0] = t
    for i in range(n):
        hist[row, 1 + i] = u[i]
        hist[row, 1 + n + i] = v[i]
    for b in range(nb):
        k = 1 + 2 * n + N_HISTORY_BEARING * b
        hist[row, k + HB_FN] = last_out[b, HB_FN]
        hist[row, k + HB_FT] = last_out[b, HB_FT]
        hist[row, k + HB_DELTA] = last_out[b, HB_DELTA]
        hist[row, k + HB_WINDOW_PEAK] = win_peak[b]
        win_peak[b] = 0.0
    if extra:
        k = 1 + 2 * n + N_HISTORY_BEARING * nb
        hist[row, k] = sv[SS_OMEGA] if spin_state else spin
        k += 1
        for a in range(na):
            hist[row, k] = amb_out[a, 0]
            hist[row, k + 1] = amb_out[a, 1]
            for j in range(4):
                hist[row, k + 2 + j] = amb_cur[a, j]
            hist[row, k + 6] = u[amb_dofs[a, AD_Y]]
            hist[row, k + 7] = u[amb_dofs[a, AD_Z]]
            hist[row, k + 8] = u[amb_dofs[a, AD_SENSOR_Y]]
            hist[row, k + 9] = u[amb_dofs[a, AD_SENSOR_Z]]
            k += N_HISTORY_AMB
        for b in range(nb):
            hist[row, k] = heat[b, HT_FRICTION_WIN]
            hist[row, k + 1] = heat[b, HT_DRAG_WIN]
            heat[b, HT_FRICTION_WIN] = 0.0
            heat[b, HT_DRAG_WIN] = 0.0
            k += N_HISTORY_HEAT
    counters[CNT_HIST_ROW] = row + 1


@njit(cache=True, fastmath=False, inline="always")
def snapshot(
    restore, u, v, a, g, g_old, fc, fc_old, win_peak, peaks, last_out, counters, spin_state,
    sv, amb_cur, amb_out, save_u, save_v, save_a, save_g, save_g_old, save_fc, save_fc_old,
    save_win, save_peaks, save_last, save_epoch, amb_save, nSc,
):  # fmt: skip
    """Save (restore=False) or restore the state a retried base step starts from: u, v, a,
    the drift force g and its previous value, the contact force fc and its previous value,
    window peaks, peaks, last bearing rows, the drift-force epochs, the spin state and the
    coil currents (the AMB force of the step's start is that of fc; nSc: the contact part of
    the Newton set, the AMB nodes' y, z follow)."""
    n = u.size
    nS = fc.size
    nb = win_peak.size
    na = amb_cur.shape[0]
    for i in range(n):
        if restore:
            u[i] = save_u[i]
            v[i] = save_v[i]
            a[i] = save_a[i]
            g[i] = save_g[i]
            g_old[i] = save_g_old[i]
        else:
            save_u[i] = u[i]
            save_v[i] = v[i]
            save_a[i] = a[i]
            save_g[i] = g[i]
            save_g_old[i] = g_old[i]
    for k in range(nS):
        if restore:
            fc[k] = save_fc[k]
            fc_old[k] = save_fc_old[k]
        else:
            save_fc[k] = fc[k]
            save_fc_old[k] = fc_old[k]
    for b in range(nb):
        if restore:
            win_peak[b] = save_win[b]
        else:
            save_win[b] = win_peak[b]
        for j in range(N_PEAKS):
            if restore:
                peaks[b, j] = save_peaks[b, j]
            else:
                save_peaks[b, j] = peaks[b, j]
        for j in range(3):
            if restore:
                last_out[b, j] = save_last[b, j]
            else:
                save_last[b, j] = last_out[b, j]
    if restore:
        counters[CNT_G_EPOCH] = save_epoch[0]
        counters[CNT_G_OLD_EPOCH] = save_epoch[1]
    else:
        save_epoch[0] = counters[CNT_G_EPOCH]
        save_epoch[1] = counters[CNT_G_OLD_EPOCH]
    if spin_state:
        if restore:
            sv[SS_OMEGA] = sv[SS_SAVE_OMEGA]
            sv[SS_PHASE] = sv[SS_SAVE_PHASE]
            sv[SS_OMEGA_DOT] = sv[SS_SAVE_OMEGA_DOT]
        else:
            sv[SS_SAVE_OMEGA] = sv[SS_OMEGA]
            sv[SS_SAVE_PHASE] = sv[SS_PHASE]
            sv[SS_SAVE_OMEGA_DOT] = sv[SS_OMEGA_DOT]
    for a_ in range(na):
        for j in range(4):
            if restore:
                amb_cur[a_, j] = amb_save[a_, j]
            else:
                amb_save[a_, j] = amb_cur[a_, j]
        # the force of the step's start is fc's (restored above)
        if restore:
            amb_out[a_, 0] = fc[nSc + 2 * a_]
            amb_out[a_, 1] = fc[nSc + 2 * a_ + 1]
