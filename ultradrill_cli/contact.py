"""Drill stem on the rock: pressure, surface displacement, stress field, ring crack, blows.

Model spec section 3 (paper section 5, eqs. 17-20).  SI units throughout.  In this module z is the
depth *into* the rock (positive downwards, the opposite of the rest of the package), r the
distance from the stem axis, stresses are tensile positive and the pressure p is compressive
positive.  Everything here is a pure function of floats / numpy arrays returning dataclasses.

Contact pressure (eq. 17)
-------------------------
``p = p0 (1 - r^2 / a^2)^n`` for r < a, zero outside (r = a counts as outside), any n > -1:
n = -1/2 is the rigid flat punch (Boussinesq 1885; Sneddon 1965), n = 0 a uniform pressure,
n = +1/2 the Hertz ellipsoid (Hertz 1882).  The total force is ``F = pi a^2 p0 / (n + 1)``
(eq. 19 for n = -1/2: F = 2 pi p0 a^2).

Surface displacement (eq. 18)
-----------------------------
Boussinesq superposition ``u_z = (1 - nu^2) / (pi E) * iint p / rho dA`` evaluated in polar
coordinates centred on the field point: the 1/rho of the kernel cancels the Jacobian, the radial
integral along each ray is closed form (an incomplete beta function, which also absorbs the
(1 - s^2/a^2)^n edge singularity), and only the smooth angular integral is left to adaptive
quadrature.  Outside the contact a substitution sin(psi) = (a / r) sin(theta) removes the
square-root endpoint of the angular range.  Reproduces eq. 20 and Hertz to ~1e-10.

Stress field
------------
Hankel-transform solution of the axisymmetric Boussinesq problem (Sneddon, *Fourier Transforms*,
1951, ch. 9; Harding & Sneddon, Proc. Camb. Phil. Soc. 41, 16-26, 1945), equivalently the
superposition of Boussinesq point loads.  With ``P(xi) = int_0^a p(s) s J0(xi s) ds`` and
``A = xi P``::

    sigma_z     = -int A (1 + xi z) e^{-xi z} J0(xi r) dxi
    tau_rz      = -int A xi z e^{-xi z} J1(xi r) dxi
    sigma_r     = -int A (1 - xi z) e^{-xi z} J0(xi r) dxi + G(r, z)
    sigma_theta = -2 nu int A e^{-xi z} J0(xi r) dxi - G(r, z)
    G(r, z)     = (1/r) int P (1 - 2 nu - xi z) e^{-xi z} J1(xi r) dxi

For a point load P = F / (2 pi) these reduce term by term to Boussinesq's closed forms
(:func:`boussinesq_point_load`).  For eq. 17 the transform is closed form by Sonine's first finite
integral (Watson, *Treatise on the Theory of Bessel Functions*, 1944, sec. 12.11):
``P(xi) = p0 a^2 Gamma(n+1) 2^n J_{n+1}(xi a) / (xi a)^{n+1}``.  Below the surface (z > 0) the
xi-integrals are done by composite Gauss-Legendre quadrature (12 nodes per oscillation, cut where
e^{-xi z} < 1e-19).  On the surface (z = 0) the same integrals are known exactly, since
``int P J1(xi r) dxi = F(r) / (2 pi r)`` with F(r) the load inside radius r::

    sigma_z = -p,  sigma_r = -p + (1 - 2 nu) F(r) / (2 pi r^2),
    sigma_theta = -2 nu p - (1 - 2 nu) F(r) / (2 pi r^2),  tau_rz = 0,

which outside any axisymmetric contact gives sigma_r = -sigma_theta = (1 - 2 nu) F / (2 pi r^2)
(Johnson, *Contact Mechanics*, 1985, sec. 3.4), and for n = 1/2 Huber's (1904) surface stresses.

Ring crack (Fig. 8b)
--------------------
The largest principal stress (tensile positive) peaks on the surface at the contact edge.  For
the flat punch the singular edge field is that of a mode-I crack tip with a negative stress
intensity, compressive in every direction, so the peak tension is the finite outside value
(1 - 2 nu) F / (2 pi a^2) at r = a+: ``F_c = 2 pi a^2 sigma_t / (1 - 2 nu)``.  For other n the
peak is searched numerically (surface in closed form, subsurface grid, local refinement).

One blow: bilinear force-penetration law (Lundberg)
---------------------------------------------------
Lundberg, "Energy transfer in percussive rock destruction I/II", Int. J. Rock Mech. Min. Sci.
10, 381-399 and 401-419 (1973); "Efficiency of percussive drilling with extension rods", ibid. 24,
213-222 (1987).  Loading along ``F = k1 d`` on virgin rock, unloading (and reloading) along the
stiffer ``F = k2 (d - d_r)`` with the permanent penetration ``d_r = d_max (1 - k1 / k2)``; the
hysteresis (1/2) F_max d_r is the energy spent on crushing.  A rigid stem of mass M arriving at
v0 moves harmonically on each branch: peak force ``v0 sqrt(M k1)``, contact time
``pi/2 (sqrt(M/k1) + sqrt(M/k2))``, rebound speed ``v0 sqrt(k1/k2)``, absorbed energy
``(1/2) M v0^2 (1 - k1/k2)``.

How k1 could come from the rock (not done here; the calibration is decided elsewhere): a flat
stem crushing a zone whose mean pressure is of the order of the compressive strength sigma_c
gives a penetration resistance ``k1 ~ c * sigma_c * a`` (force per depth: the crushed zone under a
flat punch widens in proportion to its depth, so F ~ sigma_c * 2 pi a * (c' d)), with c of order
a few; the elastic punch stiffness 2 a E / (1 - nu^2) of eq. 20 bounds k2 from above for a fresh
surface.  This module takes k1 and k2 as inputs.
"""
from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Optional

import numpy as np
from scipy import integrate, special

from .roots import bounded_minimum

__all__ = [
    "pressure",
    "total_force",
    "p0_for_force",
    "surface_displacement",
    "contact_stiffness",
    "boussinesq_point_load",
    "StressField",
    "stress_field",
    "surface_stress",
    "RingCrack",
    "ring_crack_force",
    "BlowResult",
    "blow",
    "blow_with_energy",
    "RepeatedBlowsResult",
    "repeated_blows",
    "ContactResult",
    "analyze_contact",
]


# ---------------------------------------------------------------------------- validation
def _check_n(n: float) -> float:
    n = float(n)
    if not n > -1.0:
        raise ValueError(f"pressure index n must be > -1 (load integrable), got {n}")
    return n


def _check_positive(**kw) -> None:
    for name, value in kw.items():
        if not (np.isfinite(value) and value > 0):
            raise ValueError(f"{name} must be a positive finite number, got {value}")


def _check_nu(nu: float) -> None:
    if not -1.0 < nu < 0.5:
        raise ValueError(f"Poisson ratio must lie in (-1, 0.5), got {nu}")


# ---------------------------------------------------------------------------- eq. 17, 19
def pressure(r, a: float, p0: float, n: float):
    """Contact pressure of eq. 17, ``p0 (1 - r^2/a^2)^n`` for |r| < a, 0 for |r| >= a (Pa).

    Parameters
    ----------
    r : float or array
        Distance from the stem axis (m).
    a : float
        Contact radius (m).
    p0 : float
        Pressure at the centre (Pa), compressive positive.
    n : float
        Distribution index, > -1 (-1/2 flat punch, 0 uniform, 1/2 Hertz).
    """
    n = _check_n(n)
    r = np.asarray(r, dtype=float)
    q = 1.0 - (r / a) ** 2
    inside = q > 0
    out = np.zeros_like(q)
    out[inside] = p0 * q[inside] ** n
    return out if out.ndim else float(out)


def total_force(a: float, p0: float, n: float) -> float:
    """Total force of eq. 17, ``pi a^2 p0 / (n + 1)`` (N); eq. 19 ``2 pi p0 a^2`` at n = -1/2."""
    n = _check_n(n)
    return math.pi * a * a * p0 / (n + 1.0)


def p0_for_force(force: float, a: float, n: float) -> float:
    """Centre pressure p0 (Pa) of eq. 17 carrying the total force ``force`` (N)."""
    n = _check_n(n)
    return force * (n + 1.0) / (math.pi * a * a)


def _load_inside(r, a, p0, n):
    """Load carried inside radius r, ``int_0^r 2 pi s p ds`` (N), closed form."""
    q = np.clip(1.0 - (np.asarray(r, dtype=float) / a) ** 2, 0.0, 1.0)
    return math.pi * a * a * p0 / (n + 1.0) * (1.0 - q ** (n + 1.0))


# ---------------------------------------------------------------------------- eq. 18, 20
def contact_stiffness(a: float, E: float, nu: float) -> float:
    """Elastic stiffness of a rigid flat punch on a half-space, ``2 a E / (1 - nu^2)`` (N/m).

    Eq. 20 of the paper; Boussinesq (1885), Sneddon (Int. J. Eng. Sci. 3, 47-57, 1965).
    """
    from .rock import punch_stiffness

    _check_positive(a=a, E=E)
    _check_nu(nu)
    return punch_stiffness(a, E, nu)


def _ray_integral_unit(x, n):
    """``g(x) = int_x^1 (1 - u^2)^n du`` for |x| <= 1, via the regularized incomplete beta."""
    b = special.beta(0.5, n + 1.0)
    x = np.clip(x, -1.0, 1.0)
    return 0.5 * b * (1.0 - np.sign(x) * special.betainc(0.5, n + 1.0, x * x))


def _potential_inside(r, a, n, epsrel):
    """``iint (1 - s^2/a^2)^n / rho dA`` at a surface point r < a (m)."""

    def inner(psi):
        # ray from the field point at angle psi to the outward radial direction; along it
        # 1 - s^2/a^2 = (h^2 - t^2)/a^2 with t = rho + r cos(psi), h^2 = a^2 - r^2 sin^2(psi)
        h = math.sqrt(a * a - (r * math.sin(psi)) ** 2)
        return h ** (2.0 * n + 1.0) * float(_ray_integral_unit(r * math.cos(psi) / h, n))

    # the integrand varies fastest near psi = 0 when r -> a (width ~ sqrt(1 - r/a))
    w = math.sqrt(max(1.0 - r / a, 0.0))
    pts = [p for p in (0.25 * w, w, 4.0 * w) if 0.0 < p < math.pi]
    val, _ = integrate.quad(inner, 0.0, math.pi, points=pts or None, epsabs=0.0,
                            epsrel=epsrel, limit=400)
    return 2.0 * val / a ** (2.0 * n)


def _potential_outside(r, a, n, epsrel):
    """``iint (1 - s^2/a^2)^n / rho dA`` at a surface point r >= a (m)."""
    k = a / r
    b = special.beta(0.5, n + 1.0)

    def f(theta):
        # sin(psi) = k sin(theta): chord half-length h = a cos(theta), no endpoint singularity
        c = math.cos(theta)
        return c ** (2.0 * n + 2.0) / math.sqrt(1.0 - (k * math.sin(theta)) ** 2)

    # near r = a the factor 1/sqrt(1 - k^2 sin^2) peaks at theta = pi/2
    eps = math.sqrt(max(1.0 - k, 0.0))
    pts = [p for p in (math.pi / 2 - 4 * eps, math.pi / 2 - eps) if 0.0 < p < math.pi / 2]
    val, _ = integrate.quad(f, 0.0, math.pi / 2, points=pts or None, epsabs=0.0,
                            epsrel=epsrel, limit=400)
    return 2.0 * b * a * a / r * val


def surface_displacement(r, a: float, p0: float, n: float, E: float, nu: float,
                         epsrel: float = 1e-11):
    """Vertical surface displacement under eq. 17 by Boussinesq superposition, eq. 18 (m).

    ``u_z(r) = (1 - nu^2) / (pi E) * iint p(s) / rho dA``, positive into the rock.  Computed in
    polar coordinates centred on the field point (the ray integrals are incomplete beta
    functions), leaving one smooth angular integral to adaptive quadrature.

    Checks (tests): the flat punch (n = -1/2) gives the uniform ``(1 - nu^2) F / (2 a E)`` under
    the punch (eq. 20) and ``(2/pi) arcsin(a/r)`` times it outside; Hertz (n = 1/2) gives
    ``(1 - nu^2) pi p0 (2 a^2 - r^2) / (4 a E)`` (Johnson, *Contact Mechanics*, eq. 3.41);
    far away ``(1 - nu^2) F / (pi E r)`` (Boussinesq's point load).

    Parameters
    ----------
    r : float or array
        Distances from the axis (m), >= 0.
    a, p0, n : float
        Contact radius (m), centre pressure (Pa), index (> -1).
    E, nu : float
        Young's modulus (Pa) and Poisson ratio of the rock.
    """
    n = _check_n(n)
    _check_positive(a=a, E=E)
    _check_nu(nu)
    r_arr = np.abs(np.atleast_1d(np.asarray(r, dtype=float)))
    out = np.empty_like(r_arr)
    for i, ri in enumerate(r_arr):
        if ri < a:
            phi = _potential_inside(ri, a, n, epsrel)
        else:
            phi = _potential_outside(ri, a, n, epsrel)
        out[i] = (1.0 - nu * nu) / (math.pi * E) * p0 * phi
    return out if np.ndim(r) else float(out[0])


# ---------------------------------------------------------------------------- point load
def boussinesq_point_load(rho, z, force: float, nu: float):
    """Boussinesq's stresses under a normal point load ``force`` (N, compressive) (Pa).

    Boussinesq (1885); Johnson, *Contact Mechanics* (1985), eq. 3.18 (tensile positive, z
    depth).  Returns ``(sigma_rho, sigma_psi, sigma_z, tau_rhoz)`` in cylindrical coordinates
    centred on the load, for rho > 0 or z > 0.
    """
    rho = np.asarray(rho, dtype=float)
    z = np.asarray(z, dtype=float)
    R = np.hypot(rho, z)
    c = force / (2.0 * math.pi)
    with np.errstate(divide="ignore", invalid="ignore"):
        # (1 - z/R) / rho^2 = 1 / (R (R + z)) without cancellation on the axis
        q = 1.0 / (R * (R + z))
        s_rho = c * ((1.0 - 2.0 * nu) * q - 3.0 * z * rho * rho / R**5)
        s_psi = -c * (1.0 - 2.0 * nu) * (q - z / R**3)
        s_z = -3.0 * c * z**3 / R**5
        t_rz = -3.0 * c * rho * z * z / R**5
    return s_rho, s_psi, s_z, t_rz


# ---------------------------------------------------------------------------- stress field
@dataclass
class StressField:
    """Stresses in the rock on an (r, z) grid, arrays of shape (len(r), len(z)) (Pa).

    Tensile positive; z depth into the rock.  ``sigma_1`` is the largest principal stress
    (max of the in-plane principal stress and the hoop stress); ``sigma_3`` the smallest.
    """

    r: np.ndarray
    z: np.ndarray
    sigma_r: np.ndarray
    sigma_theta: np.ndarray
    sigma_z: np.ndarray
    tau_rz: np.ndarray
    sigma_1: np.ndarray
    sigma_3: np.ndarray
    force_n: float

    def peak_tension(self) -> tuple[float, float, float]:
        """(sigma_1 max (Pa), r (m), z (m)) over the finite grid values."""
        s = np.where(np.isfinite(self.sigma_1), self.sigma_1, -np.inf)
        i, j = np.unravel_index(np.argmax(s), s.shape)
        return float(s[i, j]), float(self.r[i]), float(self.z[j])

    def von_mises(self) -> np.ndarray:
        """Von Mises equivalent stress (Pa)."""
        sr, st, sz, t = self.sigma_r, self.sigma_theta, self.sigma_z, self.tau_rz
        return np.sqrt(0.5 * ((sr - st) ** 2 + (st - sz) ** 2 + (sz - sr) ** 2) + 3 * t * t)


def _principal(sr, st, sz, trz):
    m = 0.5 * (sr + sz)
    d = np.sqrt((0.5 * (sr - sz)) ** 2 + trz * trz)
    s1 = np.maximum(m + d, st)
    s3 = np.minimum(m - d, st)
    return s1, s3


def surface_stress(r, a: float, p0: float, n: float, nu: float):
    """Exact surface stresses (z = 0) under eq. 17: (sigma_r, sigma_theta, sigma_z) (Pa).

    ``sigma_r = -p + (1 - 2 nu) F(r) / (2 pi r^2)``, ``sigma_theta = -2 nu p - (1 - 2 nu) F(r) /
    (2 pi r^2)``, ``sigma_z = -p``, F(r) the load inside r; outside the contact
    ``sigma_r = -sigma_theta = (1 - 2 nu) F / (2 pi r^2)`` (Johnson 1985, sec. 3.4; Huber 1904
    for Hertz).  At r = 0 the limit ``F(r)/(pi r^2) -> p0`` is used.
    """
    n = _check_n(n)
    r = np.abs(np.asarray(r, dtype=float))
    p = np.asarray(pressure(r, a, p0, n), dtype=float)
    with np.errstate(divide="ignore", invalid="ignore"):
        mean = np.where(r > 0, _load_inside(r, a, p0, n) / (math.pi * np.where(r > 0, r, 1.0) ** 2),
                        p0)
    sr = -p + 0.5 * (1.0 - 2.0 * nu) * mean
    st = -2.0 * nu * p - 0.5 * (1.0 - 2.0 * nu) * mean
    return sr, st, -p


def _phi_transform(x, n):
    """``Gamma(n+1) 2^n J_{n+1}(x) / x^{n+1}``: P(xi) / (p0 a^2) at x = xi a (Sonine)."""
    x = np.asarray(x, dtype=float)
    small = x < 1e-6
    xs = np.where(small, 1.0, x)
    val = special.gamma(n + 1.0) * 2.0**n * special.jv(n + 1.0, xs) / xs ** (n + 1.0)
    return np.where(small, 1.0 / (2.0 * (n + 1.0)) * (1.0 - x * x / (4.0 * (n + 2.0))), val)


def _gauss_panels(x_max: float, period: float, z_max: float, nodes: int = 12):
    """Composite Gauss-Legendre nodes on [0, x_max] for the xi-integrals (x = xi a).

    Panel width ``min(period, max(2 / z_max, x / 22))``: at most one oscillation of the Bessel
    factors, and at most a factor e^2 of decay of e^{-x z} for every depth z on the grid whose
    integrand is still alive at x (x z < 44).
    """
    g, w = np.polynomial.legendre.leggauss(nodes)
    lo = 2.0 / z_max
    edges = [0.0]
    x = 0.0
    while x < x_max:
        x = min(x + min(period, max(lo, x / 22.0)), x_max)
        edges.append(x)
    edges = np.asarray(edges)
    half = 0.5 * np.diff(edges)
    mid = 0.5 * (edges[1:] + edges[:-1])
    xs = (mid[:, None] + half[:, None] * g[None, :]).ravel()
    wx = (half[:, None] * w[None, :]).ravel()
    return xs, wx


def stress_field(r, z, a: float, p0: float, n: float, nu: float,
                 decay: float = 44.0, chunk: int = 40000) -> StressField:
    """Stresses in the rock under the pressure of eq. 17 on an (r, z) grid (Pa).

    Hankel-transform solution of the axisymmetric Boussinesq problem (Sneddon 1951; Harding &
    Sneddon 1945), i.e. the superposition of Boussinesq point loads over the contact, valid for
    any n > -1.  Below the surface the xi-integrals are done numerically (composite Gauss-
    Legendre, 12 nodes per oscillation and per e^2 of decay, cut at xi z = ``decay``); on the
    surface the exact closed forms of :func:`surface_stress` are used.  The cost grows like
    1 / min(z > 0) (about 0.05 s for 61 x 41 points down to z = 0.075 a).

    Parameters
    ----------
    r, z : array_like
        1-D grids of radius (m, >= 0) and depth (m, >= 0).
    a, p0, n : float
        Contact radius (m), centre pressure (Pa), index n > -1.
    nu : float
        Poisson ratio of the rock.

    Returns
    -------
    StressField
        sigma_r, sigma_theta, sigma_z, tau_rz, sigma_1, sigma_3 of shape (len(r), len(z)).
    """
    n = _check_n(n)
    _check_positive(a=a)
    _check_nu(nu)
    r = np.atleast_1d(np.asarray(r, dtype=float))
    z = np.atleast_1d(np.asarray(z, dtype=float))
    if r.ndim != 1 or z.ndim != 1 or np.any(r < 0) or np.any(z < 0):
        raise ValueError("r and z must be 1-D arrays of non-negative values")
    rh, zh = r / a, z / a
    shape = (r.size, z.size)
    sr = np.zeros(shape)
    st = np.zeros(shape)
    sz = np.zeros(shape)
    trz = np.zeros(shape)

    surf = zh == 0.0
    if np.any(surf):
        a_r, a_t, a_z = surface_stress(r, a, p0, n, nu)
        sr[:, surf] = a_r[:, None]
        st[:, surf] = a_t[:, None]
        sz[:, surf] = a_z[:, None]

    deep = ~surf
    if np.any(deep):
        zd = zh[deep]
        x_max = decay / zd.min()
        x, wx = _gauss_panels(x_max, 2.0 * math.pi / (1.0 + rh.max()), zd.max())
        # accumulate the five transforms (shape (nr, nz_deep)) chunk by chunk over xi
        m00 = np.zeros((r.size, zd.size))   # int x Phi e J0
        m10 = np.zeros_like(m00)            # int x Phi (x z) e J0
        t11 = np.zeros_like(m00)            # int x Phi (x z) e J1
        g0 = np.zeros_like(m00)             # int Phi e J1 / r
        g1 = np.zeros_like(m00)             # int Phi (x z) e J1 / r
        for s in range(0, x.size, chunk):
            xc, wc = x[s:s + chunk], wx[s:s + chunk]
            ph = _phi_transform(xc, n) * wc
            xr = np.outer(rh, xc)
            j0 = special.j0(xr)
            j1 = special.j1(xr)
            with np.errstate(invalid="ignore", divide="ignore"):
                j1r = np.where(rh[:, None] > 0, j1 / np.where(rh > 0, rh, 1.0)[:, None],
                               0.5 * xc[None, :])
            xz = np.outer(xc, zd)                       # (nx, nz)
            e = np.exp(-xz)
            e0 = (ph * xc)[:, None] * e                 # x Phi e
            e1 = e0 * xz
            f0 = ph[:, None] * e
            f1 = f0 * xz
            m00 += j0 @ e0
            m10 += j0 @ e1
            t11 += j1 @ e1
            g0 += j1r @ f0
            g1 += j1r @ f1
        sz[:, deep] = -p0 * (m00 + m10)
        trz[:, deep] = -p0 * t11
        sr[:, deep] = p0 * (-(m00 - m10) + (1.0 - 2.0 * nu) * g0 - g1)
        st[:, deep] = p0 * (-2.0 * nu * m00 - (1.0 - 2.0 * nu) * g0 + g1)

    s1, s3 = _principal(sr, st, sz, trz)
    return StressField(r=r, z=z, sigma_r=sr, sigma_theta=st, sigma_z=sz, tau_rz=trz,
                       sigma_1=s1, sigma_3=s3, force_n=total_force(a, p0, n))


# ---------------------------------------------------------------------------- ring crack
@dataclass
class RingCrack:
    """Force at which the peak tensile stress reaches the tensile strength.

    ``force_n`` (N); ``r_m``, ``z_m`` where the largest principal stress peaks (m);
    ``peak_stress_per_newton`` (Pa/N) is that peak for a unit force; ``method``
    ``"closed-form"`` (flat punch) or ``"numerical"``.
    """

    force_n: float
    r_m: float
    z_m: float
    peak_stress_per_newton: float
    method: str

    @property
    def position(self) -> tuple[float, float]:
        return (self.r_m, self.z_m)


def ring_crack_force(a: float, nu: float, tensile_strength: float, n: float = -0.5,
                     method: str = "auto", grid: tuple[int, int] = (61, 40)) -> RingCrack:
    """Force at which a ring crack starts: peak largest principal stress = tensile strength.

    Flat punch (n = -1/2, ``method="auto"``): the peak is the surface tension just outside the
    edge, ``(1 - 2 nu) F / (2 pi a^2)``, so ``F_c = 2 pi a^2 sigma_t / (1 - 2 nu)`` at
    (r, z) = (a, 0) (the edge singular field is compressive in every direction, see the module
    docstring).  Otherwise (or ``method="numerical"``) the largest principal stress of a unit
    force is maximised over the surface (closed form, bounded 1-D refinement) and over a
    subsurface grid of ``grid`` = (nr, nz) points on r in [0, 2a], z in (0, 1.5a].

    Parameters
    ----------
    a : float
        Contact (stem) radius (m).
    nu : float
        Poisson ratio (< 0.5: at 0.5 the surface is never in tension).
    tensile_strength : float
        Tensile strength of the rock (Pa).
    n : float
        Pressure index of eq. 17.
    """
    n = _check_n(n)
    _check_positive(a=a, tensile_strength=tensile_strength)
    _check_nu(nu)
    if method not in ("auto", "closed-form", "numerical"):
        raise ValueError(f"unknown method {method!r}")
    if method in ("auto", "closed-form") and n == -0.5:
        from .rock import ring_crack_force as flat_punch_ring_crack

        per_n = (1.0 - 2.0 * nu) / (2.0 * math.pi * a * a)
        return RingCrack(flat_punch_ring_crack(a, nu, tensile_strength), a, 0.0, per_n,
                         "closed-form")
    if method == "closed-form":
        raise ValueError("closed form only for the flat punch n = -1/2")

    p0 = p0_for_force(1.0, a, n)

    def surf_s1(rr):
        s_r, s_t, s_z = surface_stress(rr, a, p0, n, nu)
        return np.maximum(np.maximum(s_r, s_t), s_z)

    rs = np.concatenate([np.linspace(0.0, 3.0 * a, 3001), [a]])
    v = surf_s1(rs)
    i = int(np.argmax(v))
    best = (float(v[i]), float(rs[i]), 0.0)
    # refine on the surface, each side of the edge separately (the stress may jump at r = a)
    lo, hi = max(rs[i] - 1e-3 * a, 0.0), min(rs[i] + 1e-3 * a, 3.0 * a)
    for (u, w) in ((lo, min(hi, a * (1 - 1e-12))), (max(lo, a), hi)):
        if w > u:
            r_best, s_neg, _ = bounded_minimum(lambda q: -float(surf_s1(q)), u, w,
                                               xatol=1e-9 * a)
            if -s_neg > best[0]:
                best = (float(-s_neg), float(r_best), 0.0)
    nr, nz = grid
    sf = stress_field(np.linspace(0.0, 2.0 * a, nr), np.linspace(1.5 * a / nz, 1.5 * a, nz),
                      a, p0, n, nu)
    sub = sf.peak_tension()
    if sub[0] > best[0]:
        best = sub
    peak, r_pk, z_pk = best
    if not peak > 0:
        raise ValueError("no tensile stress anywhere: no ring crack (nu = 0.5?)")
    return RingCrack(tensile_strength / peak, r_pk, z_pk, peak, "numerical")


# ---------------------------------------------------------------------------- one blow
@dataclass
class BlowResult:
    """One blow of a rigid stem on the bilinear (Lundberg) rock law.

    Scalars in SI units; ``t`` (s), ``penetration`` (m, depth of the rock surface under the
    stem, from the original surface) and ``force`` (N) sample the contact densely (during the
    contact the rock surface follows the stem).  ``reloading_s`` is the time spent reloading
    elastically along k2 up to the previous peak (0 on virgin rock).
    """

    mass_kg: float
    impact_velocity_m_s: float
    k1_n_m: float
    k2_n_m: float
    initial_depth_m: float
    peak_force_n: float
    peak_penetration_m: float
    permanent_penetration_m: float
    contact_time_s: float
    energy_in_j: float
    energy_absorbed_j: float
    energy_returned_j: float
    rebound_velocity_m_s: float
    reloading_s: float
    final_depth_m: float
    envelope_depth_m: float
    t: np.ndarray = field(repr=False)
    penetration: np.ndarray = field(repr=False)
    force: np.ndarray = field(repr=False)
    velocity: np.ndarray = field(repr=False)

    def summary(self) -> dict:
        return {
            "peak_force_n": self.peak_force_n,
            "peak_penetration_m": self.peak_penetration_m,
            "permanent_penetration_m": self.permanent_penetration_m,
            "contact_time_s": self.contact_time_s,
            "energy_in_j": self.energy_in_j,
            "energy_absorbed_j": self.energy_absorbed_j,
            "energy_returned_j": self.energy_returned_j,
            "rebound_velocity_m_s": self.rebound_velocity_m_s,
        }


def _blow_state(mass, v0, k1, k2, d_r, d_env, t0, samples, threshold=0.0):
    """One blow starting on the crater bottom d_r with rock memory d_env (absolute depths).

    The threshold law (docs/model.md (M50)): on virgin rock (``d_env <= d_r``) the elastic line
    k2 reaches the crushing branch at the threshold force, ``d_env = d_r + F_c / k2``, so the
    blow is the same three phases as a reloading one.
    The reloading line ``k2 (d - d_r)`` meets the virgin line ``k1 (d - origin)`` at d_env;
    here depths are measured from the virgin-law origin ``d_env - F_env / k1``.
    Returns the phases as closed-form harmonic motions and the sampled history.
    """
    if threshold > 0.0 and d_env <= d_r:
        d_env = d_r + threshold / k2
    w1 = math.sqrt(k1 / mass)
    w2 = math.sqrt(k2 / mass)
    origin = d_env - k2 * (d_env - d_r) / k1      # where the virgin line k1 (d - origin) is 0
    ts, ds, fs, vs = [], [], [], []

    # phase A: elastic reloading along k2 from d_r towards d_env
    delta = d_env - d_r
    e_el = 0.5 * k2 * delta * delta
    ke = 0.5 * mass * v0 * v0
    if delta > 0.0 and ke <= e_el:
        # elastic blow: bounce on k2 without reaching the envelope, no new damage
        amp = v0 / w2
        tau = np.linspace(0.0, math.pi / w2, samples)
        ts.append(t0 + tau)
        ds.append(d_r + amp * np.sin(w2 * tau))
        fs.append(k2 * amp * np.sin(w2 * tau))
        vs.append(v0 * np.cos(w2 * tau))
        return dict(t_a=math.pi / w2, peak_d=d_r + amp, peak_f=k2 * amp, new_dr=d_r,
                    new_env=d_env, v_out=-v0, t_total=math.pi / w2,
                    hist=[np.concatenate(x) for x in (ts, ds, fs, vs)])
    if delta > 0.0:
        t_a = math.asin(min(1.0, w2 * delta / v0)) / w2
        v_a = math.sqrt(max(v0 * v0 - (w2 * delta) ** 2, 0.0))
        tau = np.linspace(0.0, t_a, samples)
        ts.append(t0 + tau)
        ds.append(d_r + (v0 / w2) * np.sin(w2 * tau))
        fs.append(k2 * (v0 / w2) * np.sin(w2 * tau))
        vs.append(v0 * np.cos(w2 * tau))
    else:
        t_a, v_a = 0.0, v0
    # phase B: loading along k1 from d_env (offset q0 = d_env - origin from the virgin origin)
    q0 = d_env - origin
    amp1 = math.hypot(q0, v_a / w1)
    t_b = math.atan2(v_a / w1, q0) / w1
    tau = np.linspace(0.0, t_b, samples)
    q = q0 * np.cos(w1 * tau) + (v_a / w1) * np.sin(w1 * tau)
    ts.append(t0 + t_a + tau)
    ds.append(origin + q)
    fs.append(k1 * q)
    vs.append(-q0 * w1 * np.sin(w1 * tau) + v_a * np.cos(w1 * tau))
    d_max = origin + amp1
    f_max = k1 * amp1
    # phase C: unloading along k2 to the new permanent depth
    back = f_max / k2
    new_dr = d_max - back
    t_c = 0.5 * math.pi / w2
    tau = np.linspace(0.0, t_c, samples)
    ts.append(t0 + t_a + t_b + tau)
    ds.append(new_dr + back * np.cos(w2 * tau))
    fs.append(f_max * np.cos(w2 * tau))
    vs.append(-back * w2 * np.sin(w2 * tau))
    return dict(t_a=t_a, peak_d=d_max, peak_f=f_max, new_dr=new_dr, new_env=d_max,
                v_out=-back * w2, t_total=t_a + t_b + t_c,
                hist=[np.concatenate(x) for x in (ts, ds, fs, vs)])


def _check_blow(mass, velocity, k1, k2):
    _check_positive(mass=mass, k1=k1, k2=k2)
    if not (np.isfinite(velocity) and velocity >= 0):
        raise ValueError(f"impact velocity must be >= 0 (towards the rock), got {velocity}")
    if k2 < k1:
        raise ValueError(f"unloading stiffness k2 = {k2} must be >= loading stiffness k1 = {k1}")


def blow(mass: float, velocity: float, k1: float, k2: float, initial_depth: float = 0.0,
         samples: int = 401, threshold: float = 0.0) -> BlowResult:
    """A rigid stem of mass M hitting virgin rock at ``velocity`` through the rock law.

    ``threshold`` F_c > 0: the threshold law (docs/model.md (M50)), elastic along k2 up to
    F_c, then crushing along k1; F_c = 0 is the bilinear law below.

    Lundberg (1973, 1987): loading ``F = k1 (d - d0)`` (d0 = ``initial_depth``, the bottom of a
    cleared hole), unloading ``F = k2 (d - d_r)`` with ``d_r - d0 = (d_max - d0)(1 - k1/k2)``.
    Harmonic motion on each branch gives, with v0 the impact velocity::

        F_max = v0 sqrt(M k1),  d_max - d0 = v0 sqrt(M / k1),
        t_c = pi/2 (sqrt(M/k1) + sqrt(M/k2)),  v_rebound = v0 sqrt(k1/k2),
        W_absorbed = (1/2) M v0^2 (1 - k1/k2) = (1/2) F_max (d_r - d0).

    Parameters
    ----------
    mass : float
        Stem mass (kg), rigid.
    velocity : float
        Impact velocity towards the rock (m/s), >= 0.
    k1, k2 : float
        Loading and unloading stiffness (N/m), k2 >= k1 (k2 = k1: elastic rock).
    initial_depth : float
        Depth of the (virgin) crater bottom at impact (m).
    samples : int
        Samples per branch of the time history.
    """
    _check_blow(mass, velocity, k1, k2)
    d0 = float(initial_depth)
    s = _blow_state(mass, velocity, k1, k2, d0, d0, 0.0, samples, threshold)
    return _blow_result(mass, velocity, k1, k2, d0, s)


def blow_with_energy(mass: float, energy: float, k1: float, k2: float,
                     initial_depth: float = 0.0, samples: int = 401) -> BlowResult:
    """:func:`blow` for a given impact kinetic energy (J): ``v0 = sqrt(2 W / M)``."""
    _check_positive(mass=mass)
    if not energy >= 0:
        raise ValueError(f"impact energy must be >= 0, got {energy}")
    return blow(mass, math.sqrt(2.0 * energy / mass), k1, k2, initial_depth, samples)


def _blow_result(mass, v0, k1, k2, d_start, s):
    t, d, f, v = s["hist"]
    e_in = 0.5 * mass * v0 * v0
    # a blow that crushes nothing stays on an elastic line: it absorbs nothing (exactly, not
    # the round-off of e_in - e_out)
    e_out = 0.5 * mass * s["v_out"] ** 2 if s["new_dr"] > d_start else e_in
    return BlowResult(
        mass_kg=mass, impact_velocity_m_s=v0, k1_n_m=k1, k2_n_m=k2, initial_depth_m=d_start,
        peak_force_n=s["peak_f"], peak_penetration_m=s["peak_d"] - d_start,
        permanent_penetration_m=s["new_dr"] - d_start, contact_time_s=s["t_total"],
        energy_in_j=e_in, energy_absorbed_j=e_in - e_out, energy_returned_j=e_out,
        rebound_velocity_m_s=abs(s["v_out"]), reloading_s=s["t_a"],
        final_depth_m=s["new_dr"], envelope_depth_m=s["new_env"],
        t=t, penetration=d, force=f, velocity=v,
    )


# ---------------------------------------------------------------------------- repeated blows
@dataclass
class RepeatedBlowsResult:
    """A sequence of blows on the same spot, with the rock's memory of the bilinear law.

    ``blows`` holds one :class:`BlowResult` per blow (times in the history are absolute);
    ``t``, ``penetration`` (m) and ``force`` (N) are the whole history, the rock surface
    staying at its permanent depth between blows (the invasion depth of the paper's Fig. 11).
    """

    blows: list
    t: np.ndarray = field(repr=False)
    penetration: np.ndarray = field(repr=False)
    force: np.ndarray = field(repr=False)

    @property
    def final_depth_m(self) -> float:
        return self.blows[-1].final_depth_m if self.blows else 0.0

    @property
    def energy_absorbed_j(self) -> float:
        return float(sum(b.energy_absorbed_j for b in self.blows))

    def summary(self) -> dict:
        return {
            "n_blows": len(self.blows),
            "final_depth_m": self.final_depth_m,
            "energy_absorbed_j": self.energy_absorbed_j,
            "peak_force_n": max((b.peak_force_n for b in self.blows), default=0.0),
        }


def repeated_blows(mass: float, velocities: Sequence[float], k1: float, k2: float,
                   times: Optional[Sequence[float]] = None, memory: bool = True,
                   t_end: Optional[float] = None, samples: int = 201,
                   threshold: float = 0.0) -> RepeatedBlowsResult:
    """Several blows in sequence on the bilinear rock law, accumulating permanent penetration.

    Each blow starts on the crater bottom left by the previous one (force zero there).  With
    ``memory`` (default) the rock reloads elastically along k2 up to the previous peak, where
    the reloading line meets the virgin envelope F = k1 d, and then loads along k1 (Lundberg's
    law with its loading history): a blow whose energy does not reach the envelope is purely
    elastic.  ``memory=False`` treats the crater bottom as virgin rock at every blow (crushed
    debris cleared between blows), so every blow of the same velocity adds the same depth.

    Parameters
    ----------
    mass : float
        Stem mass (kg).
    velocities : sequence of float
        Impact velocity of each blow (m/s).
    k1, k2 : float
        Loading / unloading stiffness (N/m), k2 >= k1.
    times : sequence of float, optional
        Start time of each blow (s), each no earlier than the end of the previous contact;
        default: back to back.
    t_end : float, optional
        Extend the history to this time (s).
    samples : int
        Samples per branch.
    """
    vel = [float(v) for v in velocities]
    if times is not None and len(times) != len(vel):
        raise ValueError("times and velocities must have the same length")
    for v in vel:
        _check_blow(mass, v, k1, k2)
    d_r = 0.0
    d_env = 0.0
    t_now = 0.0
    out = []
    ts, ds, fs = [np.array([0.0])], [np.array([0.0])], [np.array([0.0])]
    for i, v in enumerate(vel):
        t0 = t_now if times is None else float(times[i])
        if t0 < t_now - 1e-15:
            raise ValueError(f"blow {i} starts at {t0} s, before the previous contact ends "
                             f"({t_now} s)")
        if not memory:
            d_env = d_r
        s = _blow_state(mass, v, k1, k2, d_r, d_env, t0, samples, threshold)
        b = _blow_result(mass, v, k1, k2, d_r, s)
        out.append(b)
        ts.append(b.t)
        ds.append(b.penetration)
        fs.append(b.force)
        d_r, d_env = b.final_depth_m, b.envelope_depth_m
        t_now = t0 + b.contact_time_s
    if t_end is not None and t_end > t_now:
        ts.append(np.array([t_end]))
        ds.append(np.array([d_r]))
        fs.append(np.array([0.0]))
    return RepeatedBlowsResult(blows=out, t=np.concatenate(ts), penetration=np.concatenate(ds),
                               force=np.concatenate(fs))


# ---------------------------------------------------------------------------- whole contact
@dataclass
class ContactResult:
    """Stem on the rock for one stem radius, one rock and one blow (SI units).

    Profiles (``r_profile_m``, ``pressure_pa``, ``displacement_m``) and the stress grid
    (``stress``) are evaluated at the blow's peak force.  ``ring_crack_at_peak`` says whether
    the peak force of the blow exceeds the ring-crack force; ``peak_tensile_stress_pa`` is the
    peak largest principal stress at that force (from the ring-crack search, not the grid).
    """

    radius_m: float
    youngs_modulus_pa: float
    poisson_ratio: float
    tensile_strength_pa: float
    compressive_strength_pa: float
    n: float
    contact_stiffness_n_m: float
    ring_crack_force_n: float
    ring_crack_position: tuple
    crushing_force_n: float
    peak_force_n: float
    centre_pressure_pa: float
    peak_mean_pressure_pa: float
    elastic_displacement_m: float
    penetration_per_blow_m: float
    peak_penetration_m: float
    contact_time_s: float
    energy_in_j: float
    energy_absorbed_j: float
    energy_returned_j: float
    rebound_velocity_m_s: float
    ring_crack_at_peak: bool
    peak_tensile_stress_pa: float
    blow: BlowResult = field(repr=False)
    r_profile_m: np.ndarray = field(repr=False)
    pressure_pa: np.ndarray = field(repr=False)
    displacement_m: np.ndarray = field(repr=False)
    stress: StressField = field(repr=False)

    def summary(self) -> dict:
        """JSON-serialisable figures, names with units."""
        r_pk, z_pk = self.ring_crack_position
        return {
            "radius_m": float(self.radius_m),
            "pressure_index_n": float(self.n),
            "contact_stiffness_n_m": float(self.contact_stiffness_n_m),
            "ring_crack_force_n": float(self.ring_crack_force_n),
            "ring_crack_r_m": float(r_pk),
            "ring_crack_z_m": float(z_pk),
            "crushing_force_n": float(self.crushing_force_n),
            "peak_force_n": float(self.peak_force_n),
            "centre_pressure_pa": float(self.centre_pressure_pa),
            "peak_mean_pressure_pa": float(self.peak_mean_pressure_pa),
            "elastic_displacement_m": float(self.elastic_displacement_m),
            "penetration_per_blow_m": float(self.penetration_per_blow_m),
            "peak_penetration_m": float(self.peak_penetration_m),
            "contact_time_s": float(self.contact_time_s),
            "energy_in_j": float(self.energy_in_j),
            "energy_absorbed_j": float(self.energy_absorbed_j),
            "energy_returned_j": float(self.energy_returned_j),
            "rebound_velocity_m_s": float(self.rebound_velocity_m_s),
            "ring_crack_at_peak": bool(self.ring_crack_at_peak),
            "peak_tensile_stress_pa": float(self.peak_tensile_stress_pa),
        }


def analyze_contact(a: float, E: float, nu: float, tensile_strength: float,
                    compressive_strength: float, stem_mass: float, impact_velocity: float,
                    k1: float, k2: float, n: float = -0.5, grid: tuple[int, int] = (41, 31),
                    extent: float = 3.0, n_profile: int = 61,
                    threshold: float = 0.0) -> ContactResult:
    """Stem of radius a on a rock, hit once: stiffness, ring crack, blow, profiles, stresses.

    Parameters
    ----------
    a : float
        Stem (contact) radius (m).
    E, nu : float
        Young's modulus (Pa) and Poisson ratio of the rock.
    tensile_strength, compressive_strength : float
        Rock strengths (Pa).  The compressive strength gives ``crushing_force_n =
        pi a^2 sigma_c`` (mean pressure under the stem at the crushing strength); k1 and k2
        are inputs (see the module docstring for a crushing-law estimate of k1).
    stem_mass : float
        Stem mass (kg).
    impact_velocity : float
        Stem velocity at impact (m/s).
    k1, k2 : float
        Crushing / elastic stiffness of the rock law (N/m), k2 >= k1.
    n : float
        Pressure index of eq. 17 used for the profiles, stresses and ring crack.
    grid : (int, int)
        (nr, nz) of the stress grid on r, z in [0, extent * a].
    threshold : float
        Crushing threshold force F_c of the threshold law (N); 0: the bilinear law.
    """
    n = _check_n(n)
    _check_positive(a=a, E=E, tensile_strength=tensile_strength,
                    compressive_strength=compressive_strength)
    _check_nu(nu)
    b = blow(stem_mass, impact_velocity, k1, k2, threshold=threshold)
    k_el = contact_stiffness(a, E, nu)
    rc = ring_crack_force(a, nu, tensile_strength, n)
    f = b.peak_force_n
    p0 = p0_for_force(f, a, n)
    r_prof = np.linspace(0.0, extent * a, n_profile)
    u = surface_displacement(r_prof, a, p0, n, E, nu) if f > 0 else np.zeros_like(r_prof)
    nr, nz = grid
    sf = stress_field(np.linspace(0.0, extent * a, nr), np.linspace(0.0, extent * a, nz),
                      a, p0, n, nu)
    return ContactResult(
        radius_m=a, youngs_modulus_pa=E, poisson_ratio=nu, tensile_strength_pa=tensile_strength,
        compressive_strength_pa=compressive_strength, n=n,
        contact_stiffness_n_m=k_el, ring_crack_force_n=rc.force_n,
        ring_crack_position=rc.position, crushing_force_n=math.pi * a * a * compressive_strength,
        peak_force_n=f, centre_pressure_pa=p0, peak_mean_pressure_pa=f / (math.pi * a * a),
        elastic_displacement_m=float(surface_displacement(0.0, a, p0, n, E, nu)) if f > 0 else 0.0,
        penetration_per_blow_m=b.permanent_penetration_m,
        peak_penetration_m=b.peak_penetration_m, contact_time_s=b.contact_time_s,
        energy_in_j=b.energy_in_j, energy_absorbed_j=b.energy_absorbed_j,
        energy_returned_j=b.energy_returned_j, rebound_velocity_m_s=b.rebound_velocity_m_s,
        ring_crack_at_peak=bool(f >= rc.force_n),
        peak_tensile_stress_pa=rc.peak_stress_per_newton * f, blow=b, r_profile_m=r_prof,
        pressure_pa=np.asarray(pressure(r_prof, a, p0, n)), displacement_m=u, stress=sf,
    )


# ---- config wiring ------------------------------------------------------------------------
@dataclass
class ContactRun:
    """``udrill contact``: one blow analysed in full plus the repeated blows (Fig. 11)."""

    single: ContactResult
    repeated: RepeatedBlowsResult
    stem_velocity_m_s: float
    k1_n_m: float
    k2_n_m: float
    rock: str
    threshold_n: float = 0.0  # crushing threshold F_c of the rock law
    block_velocity_after_m_s: float | None = None  # the block after eq. 14 (None: no block)
    elastic: object = None  # rod.ElasticBlow: the same blow on the elastic stem
    status: int = 0  # result.MESSAGES["contact"]: no soft failure, bad inputs raise
    message: str = "ok"

    def summary(self) -> dict:
        """The blow's figures; the paper's LS-DYNA simulation (section 5) in ``paper``."""
        from .paper import block

        s = self.single.summary()
        rep = self.repeated.summary()
        s.update({
            "rock": self.rock,
            "stem_velocity_m_s": float(self.stem_velocity_m_s),
            "loading_stiffness_n_m": float(self.k1_n_m),
            "unloading_stiffness_n_m": float(self.k2_n_m),
            "crushing_threshold_n": float(self.threshold_n),
            "blows": int(rep["n_blows"]),
            "depth_after_blows_m": float(rep["final_depth_m"]),
            "energy_absorbed_in_blows_j": float(rep["energy_absorbed_j"]),
        })
        if self.block_velocity_after_m_s is not None:
            s["block_velocity_after_m_s"] = float(self.block_velocity_after_m_s)
        if self.elastic is not None:
            e = self.elastic.summary()
            rename = {"stem_velocity_m_s": "velocity_after_m_s",
                      "stem_vibration_energy_j": "vibration_energy_j"}
            s.update({f"elastic_stem_{rename.get(k, k)}": v for k, v in e.items()})
            s["elastic_to_rigid_peak_force"] = e["peak_force_n"] / self.single.peak_force_n
        s["paper"] = block("contact")
        return s


def analyze(cfg) -> ContactRun:
    """The stem of a validated config on its rock (pure: config in, result out).

    The blow law is the drill's (``rock.blow_law``, docs/model.md (M50)): elastic on the punch
    stiffness (eq. 20) up to the crushing threshold, then crushing with the crushed zone in
    series; unloading elastic. The stem's speed comes
    from the block hitting the resting stem (eq. 14) unless given.

    Parameters
    ----------
    cfg : DrillConfig
        A validated config; ``stem``, ``rock``, ``free_mass`` and ``simulation.contact``
        are used.

    Returns
    -------
    ContactRun
        Status 0; punch stiffness, pressure and displacement, the stress field, the ring
        crack and the blows, with ``summary()``.
    """
    from .impact_laws import stem_impact
    from .rock import blow_law

    s = cfg.simulation.contact
    m, big_m = cfg.free_mass.mass, cfg.stem.mass_kg
    law = blow_law(cfg)
    k1, k2 = law.k1, law.k2
    block_after = None
    if s.energy is not None:
        v = math.sqrt(2 * s.energy / big_m)
    elif s.velocity is not None:
        v = s.velocity
    else:
        # block (speed -block_velocity, downwards) hits the stem at rest (eq. 14)
        xdot, block_after = stem_impact(-s.block_velocity, 0.0, big_m / m, cfg.free_mass.alpha2)
        v = abs(xdot)
    rock = cfg.rock
    single = analyze_contact(cfg.stem.diameter / 2, rock.youngs_modulus, rock.poisson_ratio,
                             rock.tensile_strength, rock.compressive_strength, big_m, v, k1, k2,
                             n=s.pressure_index, grid=tuple(s.grid), extent=s.extent,
                             threshold=law.threshold)
    times = [i * s.blow_interval for i in range(s.blows)]
    rep = repeated_blows(big_m, [v] * s.blows, k1, k2, times=times, memory=s.memory,
                         t_end=s.blows * s.blow_interval, threshold=law.threshold)
    elastic = None
    if s.elastic_stem:
        elastic = elastic_blow(cfg, law, None if block_after is None else s.block_velocity, v)
    return ContactRun(single, rep, v, k1, k2, rock.name, law.threshold, block_after, elastic)


def stem_rod(cfg):
    """The config's stem as an elastic rod (:class:`ultradrill_cli.rod.Rod`): its length,
    diameter and Young's modulus, and the density that gives the stem's mass (the material's,
    unless ``stem.mass`` is set), so that the rigid and the elastic stem weigh the same, and
    with ``stem.damping: material`` the material's loss factor ``1 / q_m`` (0 when the
    material gives no ``q_m``)."""
    from .rod import Rod

    st = cfg.stem
    area = math.pi * st.diameter ** 2 / 4
    q_m = st.material.q_m
    eta = 1.0 / q_m if st.damping == "material" and q_m is not None else 0.0
    return Rod(length=st.length, area=area, density=st.mass_kg / (area * st.length),
               youngs_modulus=st.material.youngs_modulus, loss_factor=eta)


def radiation_damping(radius: float, youngs_modulus: float, poisson_ratio: float,
                      density: float) -> float:
    """Lysmer's analog of a rigid circular footing on an elastic half-space, vertical motion:
    the dashpot ``3.4 a^2 sqrt(G rho) / (1 - nu)`` (N s/m), ``G = E / 2 (1 + nu)``, beside its
    static stiffness ``4 G a / (1 - nu)`` (eq. 20's punch stiffness).

    J. Lysmer, *Vertical motion of rigid footings*, U.S. Army Engineer Waterways Experiment
    Station, contract report 3-115 (1965); the coefficient as given in F. E. Richart, J. R. Hall
    and R. D. Woods, *Vibrations of Soils and Foundations* (Prentice-Hall, 1970), not re-read in
    the original here. Frequency-independent for the dimensionless frequency
    ``a0 = omega a / c_s`` up to about 1 (the prototype's stem rings at a0 ~ 0.16 on granite).
    """
    _check_positive(a=radius, E=youngs_modulus, density=density)
    _check_nu(poisson_ratio)
    shear = youngs_modulus / (2 * (1 + poisson_ratio))
    return 3.4 * radius * radius * math.sqrt(shear * density) / (1 - poisson_ratio)


def elastic_blow(cfg, law, block_velocity, stem_velocity):
    """The blow of :func:`analyze` on the elastic stem (docs/model.md 5.7.1): the block at
    ``block_velocity`` on the resting stem in direct contact, its rebound made by the waves (no
    eq. 14, no alpha2); or, with ``block_velocity`` None, the stem arriving at ``stem_velocity``
    (m/s). With ``simulation.contact.foot_radiation`` the foot radiates into the rock through
    :func:`radiation_damping`.  The exact rod solver is lossless: the stem's material damping
    is left out over the one blow (``2 sigma t``, about 2e-3 of the stem's vibration energy
    over the 30 us of a blow at the steel's q_m; docs/model.md 5.7.5)."""
    from dataclasses import replace

    from .rod import block_blow

    rod = replace(stem_rod(cfg), loss_factor=0.0)
    rock = cfg.rock
    damping = (radiation_damping(cfg.stem.diameter / 2, rock.youngs_modulus, rock.poisson_ratio,
                                 rock.density)
               if cfg.simulation.contact.foot_radiation else 0.0)
    if block_velocity is None:
        return block_blow(rod, 0.0, 0.0, law.k1, law.k2, law.threshold,
                          stem_velocity=stem_velocity, damping=damping)
    return block_blow(rod, cfg.free_mass.mass, block_velocity, law.k1, law.k2, law.threshold,
                      damping=damping)
