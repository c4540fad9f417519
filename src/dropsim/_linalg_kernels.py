"""Numba kernels: the small linear algebra of the HHT step.

Conventions as in ``dropsim._kernels`` (``fastmath=False``). The products are written so that
LLVM vectorises them without reassociating a sum: the inner loop runs over independent
output entries (an axpy over contiguous memory), never a dot-product reduction, so each
output entry is summed in the same order as the plain loop and the result is the same to
the last bit. Banded matrices are in diagonal storage ``D[d, i] = A[i, i + offsets[d]]``.

The products called in the time loop are inlined into it and index the arrays in full
(``A[lvl, j, i]``), never through slices or views: a view costs two atomic reference-count
updates, and a step would otherwise make a few hundred of them. Imports only math and
numba.
"""

from __future__ import annotations

from numba import njit, uint64

from ._kernel_cache import lean_loading
from ._kernel_layout import X_DAMPING

lean_loading()  # numba loads the cached kernels without its compiler's refresh


@njit(cache=True, fastmath=False, inline="always")
def column_ranges(AT, lvl, lo, hi):
    """Rows lo[j] <= i < hi[j] holding the nonzeros of column j of A (AT[lvl, j, i] =
    A[i, j]; lo = hi = 0 for a zero column): the products below skip the zeros outside."""
    n = AT.shape[2]
    for j in range(AT.shape[1]):
        first = n
        last = -1
        for i in range(n):
            if AT[lvl, j, i] != 0.0:
                if first == n:
                    first = i
                last = i
        lo[j] = first if last >= 0 else 0
        hi[j] = last + 1


@njit(cache=True, fastmath=False, inline="always")
def dense_matvec_t_cols(AT, lvl, x, y, lo, hi):
    """y = A x for A given transposed per level (AT[lvl, j, i] = A[i, j], rows contiguous),
    columns added four at a time, each entry summed in column order, over the nonzero rows
    of each group of four columns (``column_ranges``; lo = 0, hi = n gives every row): the
    terms left out are zeros, so every entry is the same sum, in the same order, to the last
    bit (a block-diagonal A, e.g. rotor and rings, costs its blocks). The row index is
    unsigned (``band_matvec2_neg``): with a signed one that does not start at 0 numba
    compiles the negative-index wraparound into the loop, which then does not vectorise (it
    ran at half the speed of the whole product, measured)."""
    n = y.size
    m = x.size
    for i in range(n):
        y[i] = 0.0
    j = 0
    while j + 4 <= m:
        x0 = x[j]
        x1 = x[j + 1]
        x2 = x[j + 2]
        x3 = x[j + 3]
        i0 = min(min(lo[j], lo[j + 1]), min(lo[j + 2], lo[j + 3]))
        i1 = max(max(hi[j], hi[j + 1]), max(hi[j + 2], hi[j + 3]))
        if i1 > i0:
            b = uint64(i0)
            for q in range(uint64(i1 - i0)):
                i = b + q
                y[i] = (
                    ((y[i] + AT[lvl, j, i] * x0) + AT[lvl, j + 1, i] * x1) + AT[lvl, j + 2, i] * x2
                ) + AT[lvl, j + 3, i] * x3
        j += 4
    while j < m:
        xj = x[j]
        if hi[j] > lo[j]:
            b = uint64(lo[j])
            for q in range(uint64(hi[j] - lo[j])):
                y[b + q] += AT[lvl, j, b + q] * xj
        j += 1


@njit(cache=True, fastmath=False, inline="always")
def column_axpy(AT, lvl, j, c, y, lo, hi):
    """y += c A[:, j] over the nonzero rows lo[j] <= i < hi[j] of column j (unsigned index:
    ``dense_matvec_t_cols``)."""
    if hi[j] > lo[j]:
        b = uint64(lo[j])
        for q in range(uint64(hi[j] - lo[j])):
            y[b + q] += AT[lvl, j, b + q] * c


@njit(cache=True, fastmath=False, inline="always")
def band_matvec2_neg(offsets, B1, B2, lvl, x1, x2, y, lvl2=-1):
    """y = -(B1[lvl] x1 + B2[lvl2] x2) for banded B1, B2 (diagonal storage, common offsets;
    lvl2 = lvl unless given). The loop indices are unsigned and start at 0 on every
    diagonal, so no negative-index wraparound is compiled into the loop and it vectorises."""
    l2 = lvl if lvl2 < 0 else lvl2
    n = y.size
    for i in range(n):
        y[i] = 0.0
    for d in range(offsets.size):
        o = offsets[d]
        lo = max(0, -o)
        hi = min(n, n - o)
        ly = uint64(lo)
        lx = uint64(lo + o)
        for k in range(uint64(hi - lo)):
            y[ly + k] -= B1[lvl, d, ly + k] * x1[lx + k] + B2[l2, d, ly + k] * x2[lx + k]


@njit(cache=True, fastmath=False, inline="always")
def band_ranges(offsets, B, k, n, rng, B2):
    """rng[d] = (lo, hi): the storage indices lo <= i < hi of the nonzeros of diagonal d of
    B[k] or B2[k] (pass B twice for one matrix; lo = hi for a zero diagonal): the ranged
    products skip the zeros outside."""
    for d in range(offsets.size):
        o = offsets[d]
        first = -1
        last = -1
        for i in range(max(0, -o), min(n, n - o)):
            if B[k, d, i] != 0.0 or B2[k, d, i] != 0.0:
                if first < 0:
                    first = i
                last = i
        rng[d, 0] = first if first >= 0 else 0
        rng[d, 1] = last + 1 if first >= 0 else 0


@njit(cache=True, fastmath=False, inline="always")
def band_ranges_all(offsets, B, n, rng):
    """``band_ranges`` of every B[k] into rng[k] (rng may have more rows)."""
    for k in range(B.shape[0]):
        band_ranges(offsets, B, k, n, rng[k], B)


@njit(cache=True, fastmath=False, inline="always")
def band_matvec2_neg_r(offsets, B1, B2, lvl, x1, x2, y, rng):
    """``band_matvec2_neg`` over the ranges rng (``band_ranges`` of B1[lvl] and B2[lvl]
    together): the same sums, in the same order, without the zeros outside (lvl2 = lvl)."""
    n = y.size
    for i in range(n):
        y[i] = 0.0
    for d in range(offsets.size):
        o = offsets[d]
        lo = rng[d, 0]
        hi = rng[d, 1]
        if hi > lo:
            ly = uint64(lo)
            lx = uint64(lo + o)
            for k in range(uint64(hi - lo)):
                y[ly + k] -= B1[lvl, d, ly + k] * x1[lx + k] + B2[lvl, d, ly + k] * x2[lx + k]


@njit(cache=True, fastmath=False, inline="always")
def band_matvec_add(offsets, B, k, x, scale, y):
    """y += scale * B[k] x for banded B[k] (diagonal storage)."""
    n = y.size
    for d in range(offsets.size):
        o = offsets[d]
        lo = max(0, -o)
        hi = min(n, n - o)
        ly = uint64(lo)
        lx = uint64(lo + o)
        for q in range(uint64(hi - lo)):
            y[ly + q] += scale * (B[k, d, ly + q] * x[lx + q])


@njit(cache=True, fastmath=False, inline="always")
def band_matvec_add_row(offsets, B, k, x, scale, Y, r):
    """Y[r] += scale * B[k] x, row r of Y indexed in place (no view)."""
    n = x.size
    for d in range(offsets.size):
        o = offsets[d]
        lo = max(0, -o)
        hi = min(n, n - o)
        ly = uint64(lo)
        lx = uint64(lo + o)
        for q in range(uint64(hi - lo)):
            Y[r, ly + q] += scale * (B[k, d, ly + q] * x[lx + q])


@njit(cache=True, fastmath=False, inline="always")
def band_matvec_add_row_r(offsets, B, k, x, scale, Y, r, rng, m):
    """``band_matvec_add_row`` over the ranges rng[m] (``band_ranges`` of B[k]): the same
    sums without the zeros outside."""
    for d in range(offsets.size):
        o = offsets[d]
        lo = rng[m, d, 0]
        hi = rng[m, d, 1]
        if hi > lo:
            ly = uint64(lo)
            lx = uint64(lo + o)
            for q in range(uint64(hi - lo)):
                Y[r, ly + q] += scale * (B[k, d, ly + q] * x[lx + q])


@njit(cache=True, fastmath=False)
def band_to_dense(offsets, B, scale, A):
    """A += scale * B (B banded, A dense n x n)."""
    n = A.shape[0]
    for d in range(offsets.size):
        o = offsets[d]
        for i in range(max(0, -o), min(n, n - o)):
            A[i, i + o] += scale * B[d, i]


@njit(cache=True, fastmath=False, inline="always")
def solve_leading(A, b, x, n):
    """Solve A[:n, :n] x[:n] = b[:n] by Gaussian elimination with partial pivoting (A, b
    overwritten). Returns False for a singular matrix."""
    for k in range(n):
        p = k
        amax = abs(A[k, k])
        for i in range(k + 1, n):
            if abs(A[i, k]) > amax:
                amax = abs(A[i, k])
                p = i
        if amax == 0.0:
            return False
        if p != k:
            for j in range(n):
                tmp = A[k, j]
                A[k, j] = A[p, j]
                A[p, j] = tmp
            tmp = b[k]
            b[k] = b[p]
            b[p] = tmp
        for i in range(k + 1, n):
            m = A[i, k] / A[k, k]
            if m != 0.0:
                for j in range(k, n):
                    A[i, j] -= m * A[k, j]
                b[i] -= m * b[k]
    for i in range(n - 1, -1, -1):
        s = b[i]
        for j in range(i + 1, n):
            s -= A[i, j] * x[j]
        x[i] = s / A[i, i]
    return True


@njit(cache=True, fastmath=False)
def solve_small(A, b, x):
    """Solve A x = b by Gaussian elimination with partial pivoting (A, b overwritten).
    Returns False for a singular matrix."""
    return solve_leading(A, b, x, b.size)


@njit(cache=True, fastmath=False, inline="always")
def solve_sparse_columns(A, b, x, idx, Asub, bsub, xsub, n=-1):
    """Solve A x = b (A, b kept) where some columns of A are zero off the diagonal: their
    unknowns appear only in their own equation, so the dense solve runs on the other
    ("coupled") unknowns and these follow by one division each. For the contact Newton,
    a bearing out of contact has such columns (journal and ring DOFs: identity; ring speed:
    diagonal), so with one bearing in contact the dense system is 5 x 5, with none 0 x 0.
    idx (n,) int64, Asub (n, n), bsub, xsub (n,) are work arrays. ``n`` >= 0: the leading
    n x n system only (default: all of b). False if singular."""
    if n < 0:
        n = b.size
    nc = 0
    for m in range(n):
        coupled = False
        for k in range(n):
            if k != m and A[k, m] != 0.0:
                coupled = True
                break
        if coupled:
            idx[nc] = m
            nc += 1
    if nc > 0:
        for r in range(nc):
            bsub[r] = b[idx[r]]
            for c in range(nc):
                Asub[r, c] = A[idx[r], idx[c]]
        if not solve_leading(Asub, bsub, xsub, nc):
            return False
    # the decoupled unknowns: x_m = (b_m - sum_coupled A[m, j] x_j) / A[m, m]
    r = 0
    for m in range(n):
        if r < nc and idx[r] == m:
            x[m] = xsub[r]
            r += 1
            continue
        s = b[m]
        for q in range(nc):
            s -= A[m, idx[q]] * xsub[q]
        if A[m, m] == 0.0:
            return False
        x[m] = s / A[m, m]
    return True


@njit(cache=True, fastmath=False)
def invert_transposed(A, AT, piv):
    """AT = (A^-1)^T by LU with partial pivoting (A overwritten by its factors; piv (n,)
    int64 work). Returns False for a singular matrix."""
    n = A.shape[0]
    for k in range(n):
        p = k
        amax = abs(A[k, k])
        for i in range(k + 1, n):
            if abs(A[i, k]) > amax:
                amax = abs(A[i, k])
                p = i
        if amax == 0.0:
            return False
        piv[k] = p
        if p != k:
            for j in range(n):
                tmp = A[k, j]
                A[k, j] = A[p, j]
                A[p, j] = tmp
        inv = 1.0 / A[k, k]
        for i in range(k + 1, n):
            A[i, k] *= inv
        for i in range(k + 1, n):
            m = A[i, k]
            if m != 0.0:
                for j in range(k + 1, n):
                    A[i, j] -= m * A[k, j]
    # column e of A^-1 solves L U x = P e; AT[e] is that column (a contiguous row of AT)
    for e in range(n):
        x = AT[e]
        for i in range(n):
            x[i] = 0.0
        x[e] = 1.0
        for k in range(n):
            p = piv[k]
            if p != k:
                tmp = x[k]
                x[k] = x[p]
                x[p] = tmp
        for i in range(n):
            s = x[i]
            for j in range(i):
                s -= A[i, j] * x[j]
            x[i] = s
        for i in range(n - 1, -1, -1):
            s = x[i]
            for j in range(i + 1, n):
                s -= A[i, j] * x[j]
            x[i] = s / A[i, i]
    return True


@njit(cache=True, fastmath=False, inline="always")
def max_abs(x):
    """max |x_i| (NaN propagates: a NaN entry returns NaN)."""
    m = 0.0
    for i in range(x.size):
        a = abs(x[i])
        if a > m or a != a:
            m = a
            if a != a:
                return a
    return m


@njit(cache=True, fastmath=False, inline="always")
def interp_table(tab_t, tab, t, cur, out):
    """Linear interpolation of the table rows tab (samples at the times tab_t, any spacing)
    at time t into out, held constant outside [tab_t[0], tab_t[-1]]. cur[0] is the interval
    of the last call: it moves forward (or back, for a retried step) from there, so a run
    costs O(1) per step whatever the table's length."""
    ng = tab_t.size
    nc = tab.shape[1]
    if nc == 0:
        return
    if ng == 1 or t <= tab_t[0]:
        for j in range(nc):
            out[j] = tab[0, j]
        return
    if t >= tab_t[ng - 1]:
        for j in range(nc):
            out[j] = tab[ng - 1, j]
        return
    k = cur[0]
    if k > ng - 2:
        k = ng - 2
    while k > 0 and t < tab_t[k]:
        k -= 1
    while k < ng - 2 and t >= tab_t[k + 1]:
        k += 1
    cur[0] = k
    w = (t - tab_t[k]) / (tab_t[k + 1] - tab_t[k])
    for j in range(nc):
        out[j] = (1.0 - w) * tab[k, j] + w * tab[k + 1, j]


@njit(cache=True, fastmath=False, inline="always")
def eq8_coefficients(row, spin, out):
    """Time functions of the Eq. 8 terms (``_kernel_layout.COEF_FIELDS``) from one row of
    casing motion (``PROFILE_COLUMNS``: w, w_dot, f in frame B, SI) and the spin Omega
    (rad/s, signed): the same products as ``maneuver_terms.coefficients``."""
    wx = row[0]
    wy = row[1]
    wz = row[2]
    out[0] = wx
    out[1] = row[3]
    out[2] = spin * wx
    out[3] = wx * wx
    out[4] = wy * wy
    out[5] = wz * wz
    out[6] = wy * wz
    out[7] = row[7]
    out[8] = row[8]
    out[9] = row[4]
    out[10] = row[5]
    out[11] = wx * wy
    out[12] = wx * wz
    out[13] = spin * wy
    out[14] = spin * wz
    out[15] = row[3]
    out[16] = spin


@njit(cache=True, fastmath=False, inline="always")
def drift_force(offsets, X, X_kind, ref, lvl, cX, u, v, g):
    """g = -sum_k (cX_k - ref[lvl, k]) X_k (v for damping-like X_k, u for stiffness-like)."""
    for i in range(g.size):
        g[i] = 0.0
    for k in range(X.shape[0]):
        d = cX[k] - ref[lvl, k]
        if d != 0.0:
            if X_kind[k] == X_DAMPING:
                band_matvec_add(offsets, X, k, v, -d, g)
            else:
                band_matvec_add(offsets, X, k, u, -d, g)
