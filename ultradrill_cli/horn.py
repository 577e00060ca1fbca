"""Half-wave horns designed on their own, behind ``udrill horn`` (model spec section 1).

A horn section of radius r(z), 0 <= z <= l, is a Webster two-port in the transducer's terms
(``transducer.py``: compressive force F, velocity v towards the tip, ``[F1, v1] = T [F2, v2]``
from the front face 2 back to the rear face 1). Along it (e^{j w t})

    dF/dz = -j w rho S(z) v,        dv/dz = -j w F / (E S(z)).

Shapes (r1 at the back, r2 at the tip):

- ``uniform``, ``conical``, ``exponential``: the closed forms of ``transducer``;
- ``catenoidal`` r = r2 cosh(g (l - z)), cosh(g l) = r1/r2: closed form. With u = psi / r,
  Webster's equation becomes psi'' + (k^2 - g^2) psi = 0 since r''/r = g^2 (as for the
  exponential horn, whose r''/r = beta^2);
- ``gaussian`` r = r1 exp(-a z^2), a = ln(r1/r2) / l^2: no closed form; ``webster_numeric``
  marches the two-port with classical 4th-order Runge-Kutta (error O(h^4), checked by a
  convergence test);
- ``stepped``: two uniform halves (the classic step horn, gain = area ratio).

``design`` tunes a free-free half-wave horn to a frequency and reports its gain, its largest
stress per unit tip amplitude and where, its nodal plane, and the Rayleigh-Love estimate of
the 1-D model's own error (lateral inertia, Rayleigh's quotient with the axial mode:
df/f ~ -nu^2 int J u'^2 dz / (2 int S u^2 dz), J = pi r^4 / 2). Pure functions.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from . import transducer as tr
from .roots import bracketed_root
from .transducer import radius, webster_numeric

SHAPES = ("uniform", "stepped", "conical", "exponential", "catenoidal", "gaussian")
CLOSED_FORM = ("stepped", *tr.CLOSED_FORM_SHAPES)
__all__ = ["SHAPES", "CLOSED_FORM", "radius", "webster_numeric", "transfer", "design",
           "tuned_length", "profile_along", "HornDesign"]


# --------------------------------------------------------------------------- two-ports
# The profiles, the closed forms and the RK4 march are elements of the transducer model
# (``transducer.radius``, ``catenoid_fundamental``, ``webster_numeric``, ...): one
# implementation, used by ``transducer.horn[]`` sections and by the horns designed here.


def transfer(shape: str, omega, rho: float, modulus, r1: float, r2: float, length: float,
             steps: int = 400):
    """(A, B, C, D) of a section: closed form for every shape but ``gaussian``, which is
    marched numerically with ``steps`` RK4 steps."""
    if shape == "stepped" and r1 != r2:
        half = 0.5 * length
        return tr.matmul(tr.rod(omega, rho, modulus, math.pi * r1 * r1, half),
                         tr.rod(omega, rho, modulus, math.pi * r2 * r2, half))
    if shape not in SHAPES:
        raise ValueError(f"unknown horn shape {shape!r}; known: {', '.join(SHAPES)}")
    return tr.horn(omega, rho, modulus, r1, r2, length, shape, steps)


# --------------------------------------------------------------------------- design


@dataclass(frozen=True)
class HornDesign:
    """A half-wave horn of one shape tuned to a frequency (SI); per unit tip amplitude."""

    shape: str
    frequency_hz: float
    length_m: float
    gain: float  # |tip amplitude / back amplitude|
    max_stress_pa_per_m: float  # largest |stress| per metre of tip amplitude
    max_stress_position_m: float  # from the back face
    nodal_plane_m: float
    rayleigh_love_error: float  # relative frequency shift from lateral inertia (negative)
    z: np.ndarray
    displacement: np.ndarray  # per unit tip amplitude (real: lossless design)
    stress_pa_per_m: np.ndarray
    radius_m: np.ndarray
    closed_form: bool

    def summary(self) -> dict:
        return {"shape": self.shape, "length_m": self.length_m, "gain": self.gain,
                "max_stress_pa_per_m": self.max_stress_pa_per_m,
                "max_stress_position_m": self.max_stress_position_m,
                "nodal_plane_m": self.nodal_plane_m,
                "rayleigh_love_error": self.rayleigh_love_error,
                "closed_form": self.closed_form}


def free_free_b(shape, f, rho, modulus, r1, r2, length, steps: int = 400) -> float:
    """Im B of the section: zero where the horn, free at both ends, resonates at f."""
    return float(np.imag(transfer(shape, 2 * math.pi * f, rho, modulus, r1, r2, length,
                                  steps)[1]))


def tuned_length(shape: str, f: float, rho: float, modulus: float, r1: float,
                 r2: float) -> float:
    """The length (m) of the first free-free longitudinal mode at f: the first zero of B
    past a fifth of the uniform bar's half wavelength (B -> 0 also as the length -> 0)."""
    half = math.sqrt(modulus / rho) / (2 * f)
    grid = np.linspace(0.2 * half, 3.0 * half, 141)
    # the scan only looks for a sign change: a coarse march is enough there
    vals = [free_free_b(shape, f, rho, modulus, r1, r2, L, 40) for L in grid]
    for a, b, va, vb in zip(grid, grid[1:], vals, vals[1:]):
        if va == 0:
            return float(a)
        if va * vb < 0:
            return float(bracketed_root(lambda L: free_free_b(shape, f, rho, modulus, r1, r2,
                                                              L), a, b, xtol=1e-14, rtol=1e-13))
    raise ValueError(f"no half-wave {shape} horn resonates at {f:g} Hz up to "
                     f"{grid[-1]:.4g} m (below the cut-off of this flare?)")


def profile_along(shape, omega, rho, modulus, r1, r2, length, npts: int = 801):
    """z, F(z), v(z) of the free-free mode with unit tip velocity (lossless), marched
    from the tip; stepped horns are marched half by half (F and v continuous at the step)."""
    if shape == "stepped":
        half = 0.5 * length
        n = (npts - 1) // 2
        za, sa = tr.webster_march("uniform", omega, rho, modulus, r2, r2, half, n, half,
                                  0.0, [0.0, 1.0])
        zb, sb = tr.webster_march("uniform", omega, rho, modulus, r1, r1, half, n, half,
                                  0.0, sa[-1])
        z = np.concatenate([zb[::-1], (za[::-1] + half)[1:]])
        states = list(sb[::-1]) + list(sa[::-1])[1:]
    else:
        zs, st = tr.webster_march(shape, omega, rho, modulus, r1, r2, length, npts - 1,
                                  length, 0.0, [0.0, 1.0])
        z, states = zs[::-1], st[::-1]
    F = np.array([s[0] for s in states])
    v = np.array([s[1] for s in states])
    return z, F, v


def design(shape: str, f: float, rho: float, modulus: float, nu: float, r1: float,
           r2: float, npts: int = 801) -> HornDesign:
    """Tune a half-wave horn of ``shape`` (back radius r1, tip radius r2, lossless modulus)
    to f and describe it (see the module docstring)."""
    L = tuned_length(shape, f, rho, modulus, r1, r2)
    omega = 2 * math.pi * f
    a, b, c, d = transfer(shape, omega, rho, modulus, r1, r2, L, steps=2000)
    gain = float(1.0 / abs(d))  # F2 = 0: v1 = D v2
    z, F, v = profile_along(shape, omega, rho, modulus, r1, r2, L, npts)
    if shape == "stepped":
        r = np.where(z < 0.5 * L, r1, r2)
        # the node of the march at the step belongs to both halves: the stress there is the
        # larger one, on the thin side
        r = np.where(np.isclose(z, 0.5 * L), r2, r)
    else:
        r = radius(shape, r1, r2, L, z)
    area = math.pi * r * r
    # lossless, unit tip velocity: v real, F imaginary. Scaled by j w to a unit tip
    # displacement u2 = 1: u(z) = v(z), and the compressive force j w F is real
    u = np.real(v)
    stress = np.real(1j * omega * F) / area
    i = int(np.argmax(np.abs(stress)))
    node = _node(z, u)
    rl = _rayleigh_love(z, u, r, nu)
    return HornDesign(shape, f, L, gain, float(abs(stress[i])), float(z[i]), node, rl, z, u,
                      stress, r, shape in CLOSED_FORM)


def _node(z, u) -> float:
    for i in range(len(z) - 1):
        if u[i] == 0:
            return float(z[i])
        if u[i] * u[i + 1] < 0:
            return float(z[i] - u[i] * (z[i + 1] - z[i]) / (u[i + 1] - u[i]))
    return math.nan


def _rayleigh_love(z, u, r, nu) -> float:
    """Relative frequency shift from lateral inertia (Rayleigh's quotient, axial mode)."""
    du = np.gradient(u, z)
    j = 0.5 * math.pi * r**4
    s = math.pi * r * r
    return float(-0.5 * nu * nu * np.trapezoid(j * du * du, z) / np.trapezoid(s * u * u, z))
