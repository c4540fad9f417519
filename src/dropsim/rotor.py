"""Rotor model: Timoshenko shaft elements, rigid disks, unbalance; assembly to 4 DOF per node.

Frame B (docs/frames_and_formats.md): x along the rotor axis, y lateral, z up. Node DOFs
[y, z, thy, thz] (m, m, rad, rad) with slopes dy/dx = thz and dz/dx = -thy, so the x-y
bending plane carries (y, thz) and the x-z plane carries (z, -thy). Each plane uses the
standard Timoshenko element on (w, psi) with psi = dw/dx when shear is neglected (Friswell
et al., *Dynamics of Rotating Machines*, Sec. 5.4; Nelson, J. Mech. Des. 102, 1980), and the
planes are mapped onto the node DOFs by the sign maps ``_TY`` and ``_TZ``. Rotor spin Omega
is about +x. Tapered elements integrate the same shape functions over the varying section.

Gyroscopic convention: a disk obeys Id thy'' + Ip Omega thz' = My and
Id thz'' - Ip Omega thy' = Mz (angular momentum Ip Omega along the tilted axis), i.e. the
global equation is M q'' + (C + Omega G) q' + K q = F with G skew.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .maneuver_terms import shape_function_derivatives, shape_functions
from .params import DiskParams, Params, RotorParams

DOF_PER_NODE = 4

# Element DOFs [y1, z1, thy1, thz1, y2, z2, thy2, thz2] -> plane variables (w1, psi1, w2, psi2)
_TY = np.zeros((4, 8))
_TY[0, 0] = _TY[1, 3] = _TY[2, 4] = _TY[3, 7] = 1.0  # (y, thz)
_TZ = np.zeros((4, 8))
_TZ[0, 1] = _TZ[2, 5] = 1.0  # z
_TZ[1, 2] = _TZ[3, 6] = -1.0  # psi_z = dz/dx = -thy


def cowper_shear_coefficient(poisson: float, inner_over_outer: float = 0.0) -> float:
    """Cowper (1966) shear coefficient of a hollow circular section, ratio m = Di/Do."""
    m2 = inner_over_outer**2
    nu = poisson
    return 6.0 * (1 + nu) * (1 + m2) ** 2 / ((7 + 6 * nu) * (1 + m2) ** 2 + (20 + 12 * nu) * m2)


def section_properties(d_outer: float, d_inner: float) -> tuple[float, float]:
    """Area (m^2) and second moment of area (m^4) of a circular tube."""
    area = math.pi / 4.0 * (d_outer**2 - d_inner**2)
    inertia = math.pi / 64.0 * (d_outer**4 - d_inner**4)
    return area, inertia


def timoshenko_plane_matrices(
    rho: float, E: float, G_shear: float, kappa: float, area: float, inertia: float, L: float
) -> tuple[np.ndarray, np.ndarray, np.ndarray, float]:
    """One bending plane of a Timoshenko element on (w1, psi1, w2, psi2).

    Returns translational mass, rotary-inertia mass (per unit diametral inertia rho I), the
    bending+shear stiffness and Phi = 12 E I / (kappa G A L^2). Friswell et al. Eqs. 5.84-5.86.
    """
    phi = 12.0 * E * inertia / (kappa * G_shear * area * L**2)
    d = 1.0 + phi
    m1 = 312 + 588 * phi + 280 * phi**2
    m2 = (44 + 77 * phi + 35 * phi**2) * L
    m3 = 108 + 252 * phi + 140 * phi**2
    m4 = -(26 + 63 * phi + 35 * phi**2) * L
    m5 = (8 + 14 * phi + 7 * phi**2) * L**2
    m6 = -(6 + 14 * phi + 7 * phi**2) * L**2
    mt = (
        rho
        * area
        * L
        / (840.0 * d**2)
        * np.array([[m1, m2, m3, m4], [m2, m5, -m4, m6], [m3, -m4, m1, -m2], [m4, m6, -m2, m5]])
    )
    r1 = 36.0
    r2 = (3 - 15 * phi) * L
    r3 = (4 + 5 * phi + 10 * phi**2) * L**2
    r4 = (-1 - 5 * phi + 5 * phi**2) * L**2
    mr = (
        rho
        * inertia
        / (30.0 * d**2 * L)
        * np.array([[r1, r2, -r1, r2], [r2, r3, -r2, r4], [-r1, -r2, r1, -r2], [r2, r4, -r2, r3]])
    )
    k = (
        E
        * inertia
        / (d * L**3)
        * np.array(
            [
                [12, 6 * L, -12, 6 * L],
                [6 * L, (4 + phi) * L**2, -6 * L, (2 - phi) * L**2],
                [-12, -6 * L, 12, -6 * L],
                [6 * L, (2 - phi) * L**2, -6 * L, (4 + phi) * L**2],
            ]
        )
    )
    return mt, mr, k, phi


def shaft_element(
    rho: float, E: float, nu: float, d_outer: float, d_inner: float, L: float
) -> tuple[np.ndarray, np.ndarray, np.ndarray, float]:
    """8x8 mass, stiffness and gyroscopic (per unit Omega) matrices of a spinning Timoshenko
    shaft element in node DOFs [y1, z1, thy1, thz1, y2, z2, thy2, thz2]; and its Phi."""
    area, inertia = section_properties(d_outer, d_inner)
    kappa = cowper_shear_coefficient(nu, d_inner / d_outer)
    g_shear = E / (2.0 * (1.0 + nu))
    mt, mr, k, phi = timoshenko_plane_matrices(rho, E, g_shear, kappa, area, inertia, L)
    m_pl = mt + mr
    M = _TY.T @ m_pl @ _TY + _TZ.T @ m_pl @ _TZ
    K = _TY.T @ k @ _TY + _TZ.T @ k @ _TZ
    # Polar inertia per length is 2 rho I: the spin term of the kinetic energy per length is
    # -rho 2I Omega psi_y psi_z' (from Ip Omega thz thy'), giving G = Ty^T 2Mr Tz - Tz^T 2Mr Ty.
    G = _TY.T @ (2.0 * mr) @ _TZ - _TZ.T @ (2.0 * mr) @ _TY
    return M, K, G, phi


#: Gauss-Legendre points for tapered elements: A is quadratic and I quartic in s, the shape
#: functions cubic, so the integrands are of degree <= 10; 6 points are exact to degree 11.
_TAPER_GAUSS = 6


def tube_section(diameters: tuple[float, float, float, float], xi: np.ndarray):
    """Area (m^2) and second moment of area (m^4) at xi = s/L of a tube whose outer and inner
    diameters (m) vary linearly from (do1, di1) to (do2, di2)."""
    do1, di1, do2, di2 = diameters
    do = do1 + (do2 - do1) * xi
    di = di1 + (di2 - di1) * xi
    return np.pi / 4.0 * (do**2 - di**2), np.pi / 64.0 * (do**4 - di**4)


def tapered_shaft_element(
    rho: float, E: float, nu: float, diameters: tuple[float, float, float, float], L: float
) -> tuple[np.ndarray, np.ndarray, np.ndarray, float]:
    """8x8 M, K, G (per unit Omega) and Phi of a Timoshenko element whose diameters vary
    linearly along it: energy integrals int rho A Nt'Nt + rho I Nr'Nr (mass),
    int E I Nr_x' Nr_x + kappa G A (Nt_x - Nr)'(Nt_x - Nr) (stiffness) by Gauss quadrature
    with the shape functions of the mean section's Phi. For a uniform element this is the
    closed form of ``shaft_element`` to round-off (tested)."""
    do1, di1, do2, di2 = diameters
    a_m, i_m = tube_section(diameters, np.array([0.5]))
    kappa = cowper_shear_coefficient(nu, 0.5 * (di1 + di2) / (0.5 * (do1 + do2)))
    g_shear = E / (2.0 * (1.0 + nu))
    phi = float(12.0 * E * i_m[0] / (kappa * g_shear * a_m[0] * L**2))
    xg, wg = np.polynomial.legendre.leggauss(_TAPER_GAUSS)
    xi = 0.5 * (xg + 1.0)
    w = 0.5 * wg * L
    area, inertia = tube_section(diameters, xi)
    nt, nr = shape_functions(xi, L, phi)
    dnt, dnr = shape_function_derivatives(xi, L, phi)
    gam = dnt - nr
    mt = np.einsum("g,gi,gj->ij", w * rho * area, nt, nt)
    mr = np.einsum("g,gi,gj->ij", w * rho * inertia, nr, nr)
    k = np.einsum("g,gi,gj->ij", w * E * inertia, dnr, dnr) + np.einsum(
        "g,gi,gj->ij", w * kappa * g_shear * area, gam, gam
    )
    m_pl = mt + mr
    M = _TY.T @ m_pl @ _TY + _TZ.T @ m_pl @ _TZ
    K = _TY.T @ k @ _TY + _TZ.T @ k @ _TZ
    G = _TY.T @ (2.0 * mr) @ _TZ - _TZ.T @ (2.0 * mr) @ _TY
    return M, K, G, phi


def disk_properties(
    rho: float, d_outer: float, d_inner: float, thickness: float
) -> tuple[float, float, float]:
    """Mass (kg), diametral and polar moments of inertia (kg m^2) of a rigid annular disk."""
    m = rho * math.pi / 4.0 * (d_outer**2 - d_inner**2) * thickness
    ip = m * (d_outer**2 + d_inner**2) / 8.0
    idiam = ip / 2.0 + m * thickness**2 / 12.0
    return m, idiam, ip


@dataclass(frozen=True)
class RotorModel:
    """Assembled rotor (built once per parameter set). SI units, frame B, DOFs as above.

    ``M``, ``K``, ``C`` (Rayleigh) and ``G`` (gyroscopic per unit spin, so the damping matrix
    is C + Omega G) are (n, n); ``unbalance_cos`` / ``unbalance_sin`` are the unbalance
    forces per Omega^2 (N s^2): F_un(t) = Omega^2 (cos(Omega t) U_c + sin(Omega t) U_s).
    """

    node_x: np.ndarray
    M: np.ndarray
    K: np.ndarray
    C: np.ndarray
    G: np.ndarray
    unbalance_cos: np.ndarray
    unbalance_sin: np.ndarray
    element_phi: np.ndarray
    #: per element: density (kg/m^3), cross-section area (m^2) and second moment of area
    #: (m^4) of its section, what the Eq. 8 element terms need
    element_density: np.ndarray
    element_area: np.ndarray
    element_inertia: np.ndarray
    #: per element (outer start, inner start, outer end, inner end) diameters, m
    element_diameters: np.ndarray
    disk_nodes: tuple[int, ...]
    disk_mass: tuple[float, ...]
    disk_Id: tuple[float, ...]
    disk_Ip: tuple[float, ...]
    shaft_mass: float
    total_mass: float
    polar_inertia: float
    mass_centre_x: float

    @property
    def n_dof(self) -> int:
        return self.M.shape[0]

    @property
    def n_nodes(self) -> int:
        return self.node_x.size

    def dof(self, node: int, which: str) -> int:
        """Global DOF index of ``which`` in {'y', 'z', 'thy', 'thz'} at ``node``."""
        return DOF_PER_NODE * node + ("y", "z", "thy", "thz").index(which)

    def translation(self, axis: str) -> np.ndarray:
        """Rigid-body unit translation along 'y' or 'z' (1 on every node's y or z DOF)."""
        v = np.zeros(self.n_dof)
        v[("y", "z").index(axis) :: DOF_PER_NODE] = 1.0
        return v


def assemble_shaft(
    rho: float, E: float, nu: float, lengths, d_outer, d_inner
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Assemble a shaft of Timoshenko elements (SI): M, K, G (per unit Omega), node x, Phi."""
    lengths = np.asarray(lengths, float)
    n_nodes = lengths.size + 1
    n = DOF_PER_NODE * n_nodes
    M = np.zeros((n, n))
    K = np.zeros((n, n))
    G = np.zeros((n, n))
    phis = np.empty(lengths.size)
    for e, L in enumerate(lengths):
        Me, Ke, Ge, phis[e] = shaft_element(rho, E, nu, d_outer[e], d_inner[e], L)
        sl = slice(DOF_PER_NODE * e, DOF_PER_NODE * e + 8)
        M[sl, sl] += Me
        K[sl, sl] += Ke
        G[sl, sl] += Ge
    return M, K, G, np.concatenate([[0.0], np.cumsum(lengths)]), phis


def add_disk(M: np.ndarray, G: np.ndarray, node: int, m: float, Id: float, Ip: float) -> None:
    """Add a rigid disk at ``node`` in place: mass, diametral inertia, gyroscopic coupling."""
    k = DOF_PER_NODE * node
    M[k, k] += m
    M[k + 1, k + 1] += m
    M[k + 2, k + 2] += Id
    M[k + 3, k + 3] += Id
    G[k + 2, k + 3] += Ip
    G[k + 3, k + 2] -= Ip


def _disk_inertia(r: RotorParams, disk: DiskParams) -> tuple[float, float, float]:
    """Mass (kg), diametral and polar inertia (kg m^2) of a disk: from its geometry, or as
    given (``DiskParams`` takes all of one form and none of the other)."""
    if disk.from_geometry:
        d_o, d_i, t = disk.outer_diameter_mm, disk.inner_diameter_mm, disk.thickness_mm
        assert d_o is not None and d_i is not None and t is not None
        rho = r.material(disk.material).density_kg_m3
        return disk_properties(rho, d_o * 1e-3, d_i * 1e-3, t * 1e-3)
    m, idiam, ip = disk.mass_kg, disk.Id_kg_m2, disk.Ip_kg_m2
    assert m is not None and idiam is not None and ip is not None
    return m, idiam, ip


def build_rotor(params: Params) -> RotorModel:
    """Assemble the rotor of ``params.rotor``: elements (each with its material, hollow or
    tapered), rigid disks (mass from geometry or given), unbalance; SI from the parameters'
    ``*_m`` properties."""
    r = params.rotor
    ne = len(r.elements)
    n = DOF_PER_NODE * (ne + 1)
    M = np.zeros((n, n))
    K = np.zeros((n, n))
    G = np.zeros((n, n))
    lengths = np.array([e.length_m for e in r.elements])
    node_x = np.concatenate([[0.0], np.cumsum(lengths)])
    phis = np.empty(ne)
    dens = np.empty(ne)
    areas = np.empty(ne)
    inertias = np.empty(ne)
    diam = np.array([e.diameters_m for e in r.elements]).reshape(ne, 4)
    shaft_mass = mx = polar = 0.0
    xg, wg = np.polynomial.legendre.leggauss(_TAPER_GAUSS)
    xi = 0.5 * (xg + 1.0)
    for i, el in enumerate(r.elements):
        mat = r.material(el.material)
        L = lengths[i]
        do1, di1, do2, di2 = diam[i]
        if el.tapered:
            Me, Ke, Ge, phis[i] = tapered_shaft_element(
                mat.density_kg_m3, mat.youngs_modulus_Pa, mat.poisson_ratio, tuple(diam[i]), L
            )
        else:
            Me, Ke, Ge, phis[i] = shaft_element(
                mat.density_kg_m3, mat.youngs_modulus_Pa, mat.poisson_ratio, do1, di1, L
            )
        sl = slice(DOF_PER_NODE * i, DOF_PER_NODE * i + 8)
        M[sl, sl] += Me
        K[sl, sl] += Ke
        G[sl, sl] += Ge
        a_g, i_g = tube_section(tuple(diam[i]), xi)
        w = 0.5 * wg * L
        dens[i] = mat.density_kg_m3
        areas[i] = float(w @ a_g) / L  # mean area and second moment over the element
        inertias[i] = float(w @ i_g) / L
        m_e = mat.density_kg_m3 * float(w @ a_g)
        shaft_mass += m_e
        mx += mat.density_kg_m3 * float(w @ (a_g * (node_x[i] + xi * L)))
        polar += mat.density_kg_m3 * 2.0 * float(w @ i_g)
    uc = np.zeros(n)
    us = np.zeros(n)
    dm, did, dip, dn = [], [], [], []
    for disk in r.disks:
        m, idiam, ip = _disk_inertia(r, disk)
        add_disk(M, G, disk.node, m, idiam, ip)
        k = DOF_PER_NODE * disk.node
        if disk.unbalance_kg_m is not None:
            me = disk.unbalance_kg_m
        else:
            me = m * (disk.eccentricity_mm or 0.0) * 1e-3
        ph = math.radians(disk.unbalance_phase_deg)
        uc[k] += me * math.cos(ph)
        uc[k + 1] += me * math.sin(ph)
        us[k] -= me * math.sin(ph)
        us[k + 1] += me * math.cos(ph)
        dm.append(m)
        did.append(idiam)
        dip.append(ip)
        dn.append(disk.node)
        polar += ip
        mx += m * node_x[disk.node]
    total = shaft_mass + sum(dm)
    C = r.rayleigh_alpha_1_s * M + r.rayleigh_beta_s * K
    return RotorModel(
        node_x=node_x,
        M=M,
        K=K,
        C=C,
        G=G,
        unbalance_cos=uc,
        unbalance_sin=us,
        element_phi=phis,
        element_density=dens,
        element_area=areas,
        element_inertia=inertias,
        element_diameters=diam,
        disk_nodes=tuple(dn),
        disk_mass=tuple(dm),
        disk_Id=tuple(did),
        disk_Ip=tuple(dip),
        shaft_mass=shaft_mass,
        total_mass=total,
        polar_inertia=polar,
        mass_centre_x=mx / total,
    )
