"""Electro-acoustic model of the Langevin transducer (docs/model.md section 1; paper eq. 1).

Every part is a two-port in force F (compressive, transmitted forward) and particle velocity
v (towards the horn tip), written as a transfer matrix ``[F1, v1] = T [F2, v2]`` from its
front face (2) back to its rear face (1). A uniform rod's matrix is the T-network of eq. 1
(Z_L = j Z0 tan(kl/2), Z_C = Z0 / (j sin kl)) in a form that stays finite where sin kl = 0,
i.e. exactly at the antiresonances a designer looks for.

The ceramic stack uses Mason's model for a slender 33-mode bar: D is uniform along each ring,
so the ring is the stiffened rod (v^D) plus one electrically driven force
``f_e = N V + N^2 / (j w C0) (v2 - v1)`` on both faces, and draws the current
``I = j w C0 V + N (v2 - v1)``. The rings share the voltage (electrically in parallel,
alternately poled and wired, so all driven in phase) and the stack is folded through them as
an affine map of (F, v, V). The bolt is either one more rod in the chain (``series``: the
paper's network) or a rod tied to the back face and the stack/horn interface, in parallel
with back mass and stack (``parallel``: the physics); both reduce to at most a 2x2 solve per
frequency, vectorized over frequency.

Losses enter through complex primary constants (spec section 1, e^{j w t}):
E* = E (1 + j/Q) for metals, s33^E* = s33^E (1 - j/Q_m), eps33^T* = eps33^T (1 - j tan d).

All functions here are pure: arrays in, arrays out.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace

import numpy as np

from . import paper, result
from .config import EPS0, DrillConfig, ElasticMaterial, PiezoMaterial, Transducer
from .roots import bounded_minimum, bracketed_root

CHUNK = 8192  # frequencies per vectorized pass: keeps the working arrays in cache


# --------------------------------------------------------------------------- two-ports


def cos_sin(x):
    """cos x and sin x of a complex array from one complex exponential (2.5x faster than
    np.cos and np.sin; sin of very small arguments taken directly to keep its precision)."""
    e = np.exp(1j * x)
    ei = 1 / e
    c = (e + ei) * 0.5
    s = (e - ei) * -0.5j
    small = np.abs(x) < 1e-3
    if np.any(small):
        s = np.where(small, np.sin(x), s)
    return c, s


def rod(omega, rho, modulus, area, length):
    """Transfer matrix (A, B, C, D) of a uniform rod; ``modulus`` may be complex (losses)."""
    z0 = area * np.sqrt(rho * modulus)
    c, s = cos_sin(omega * (np.sqrt(rho / modulus) * length))
    return c, 1j * z0 * s, 1j * s / z0, c


def cone(omega, rho, modulus, r1, r2, length):
    """Transfer matrix of a conical section, radius r1 -> r2 linearly (closed form).

    Webster's solutions u = (P cos k(z - l) + Q sin k(z - l)) / zeta, zeta the distance from
    the apex, written with g = 1/zeta1 = slope / r1, so the uniform rod is the case g = 0
    and nearly uniform cones lose no precision.
    """
    k = omega * np.sqrt(rho / modulus)
    c, s = cos_sin(k * length)
    g = (r2 - r1) / length / r1
    ratio = r2 / r1
    s1 = math.pi * r1 * r1
    s2 = math.pi * r2 * r2
    a = (c + s * g / k) / ratio
    b = modulus * s1 / (1j * omega) * (-k * s * ratio + c * length * g * g - s * g * g / k)
    cc = 1j * omega * s * ratio / (modulus * s2 * k)
    d = ratio * c - s * g / k
    return a, b, cc, d


#: horn shapes with a closed-form two-port, and those marched numerically
CLOSED_FORM_SHAPES = ("uniform", "conical", "exponential", "catenoidal")
NUMERIC_SHAPES = ("gaussian",)
#: RK4 steps of a numerically marched section in the transducer (error O(steps^-4): about
#: 1e-10 relative for a quarter-wave section; tests/test_horn.py shows the order)
WEBSTER_STEPS = 256


def radius(shape: str, r1: float, r2: float, length: float, z):
    """The radius at z (m) of a section of the shape, r1 at z = 0, r2 at z = length:
    uniform r1; conical linear; exponential r1 exp(-beta z); catenoidal r2 cosh(g (l - z))
    with cosh(g l) = r1 / r2; gaussian r1 exp(-a z^2) with a l^2 = ln(r1 / r2); stepped r1
    on the back half, r2 on the front half."""
    z = np.asarray(z, dtype=float)
    if shape == "uniform" or r1 == r2:
        return np.full_like(z, r1)
    if shape == "conical":
        return r1 + (r2 - r1) * z / length
    if shape == "exponential":
        return r1 * np.exp(-math.log(r1 / r2) * z / length)
    if shape == "catenoidal":
        g = catenoid_g(r1, r2, length)
        return r2 * np.cosh(g * (length - z))
    if shape == "gaussian":
        return r1 * np.exp(-math.log(r1 / r2) * (z / length) ** 2)
    if shape == "stepped":
        return np.where(z < 0.5 * length, r1, r2)
    raise ValueError(f"unknown horn shape {shape!r}")


def catenoid_g(r1: float, r2: float, length: float) -> float:
    """The flare g of a catenoidal section, cosh(g l) = r1 / r2."""
    if r1 < r2:
        raise ValueError("a catenoidal horn narrows towards the tip: r1 >= r2")
    return math.acosh(r1 / r2) / length


def phi_ratio(p0, p1):
    """T = Phi(0) Phi(l)^-1 of two fundamental matrices (fa, fb, va, vb)."""
    fa0, fb0, va0, vb0 = p0
    fa1, fb1, va1, vb1 = p1
    det = fa1 * vb1 - fb1 * va1
    return ((fa0 * vb1 - fb0 * va1) / det, (-fa0 * fb1 + fb0 * fa1) / det,
            (va0 * vb1 - vb0 * va1) / det, (-va0 * fb1 + vb0 * fa1) / det)


def _exp_fundamental(z, omega, rho, modulus, r1, r2, length):
    """Fundamental solution matrix [[F_a, F_b], [v_a, v_b]] of Webster's equation at z for
    an exponential section, radius r1 exp(-beta z): u = e^{beta z} (cos k'z, sin k'z / k'),
    k'^2 = k^2 - beta^2 (below cut-off k' is imaginary: the same formulas hold)."""
    k = omega * np.sqrt(rho / modulus)
    beta = math.log(r1 / r2) / length
    s1 = math.pi * r1 * r1
    kp = np.sqrt(k * k - beta * beta + 0j)
    c = np.cos(kp * z)
    sn = z * np.sinc(kp * z / np.pi)  # sin(k'z)/k', regular at k' = 0
    e = math.exp(beta * z)
    area = s1 * math.exp(-2 * beta * z)
    dua = e * (beta * c - kp * np.sin(kp * z))
    dub = e * (beta * sn + c)
    fa = -modulus * area * dua
    fb = -modulus * area * dub
    va = 1j * omega * e * c
    vb = 1j * omega * e * sn
    return fa, fb, va, vb


def catenoid_fundamental(z, omega, rho, modulus, r1, r2, length):
    """[[F_a, F_b], [v_a, v_b]] at z of a catenoidal section r2 cosh(g (l - z)). With
    u = psi / r Webster's equation becomes psi'' + (k^2 - g^2) psi = 0, since r''/r = g^2:
    u = (cos k'z, sin k'z / k') / r, k'^2 = k^2 - g^2 (imaginary k' below cut-off: the same
    formulas hold)."""
    k = omega * np.sqrt(rho / modulus)
    g = catenoid_g(r1, r2, length)
    kp = np.sqrt(k * k - g * g + 0j)
    r = r2 * math.cosh(g * (length - z))
    dr = -g * r2 * math.sinh(g * (length - z))
    c = np.cos(kp * z)
    sn = z * np.sinc(kp * z / np.pi)  # sin(k'z)/k', regular at k' = 0
    dpa, dpb = -kp * np.sin(kp * z), c
    dua = dpa / r - c * dr / (r * r)
    dub = dpb / r - sn * dr / (r * r)
    area = math.pi * r * r
    return (-modulus * area * dua, -modulus * area * dub, 1j * omega * c / r,
            1j * omega * sn / r)


def webster_march(shape, omega, rho, modulus, r1, r2, length, steps, z_from, z_to, x_end):
    """Classical RK4 march of Webster's two-port, dF/dz = -j w rho S v, dv/dz = -j w F / (E S),
    for the profile ``radius(shape, r1, r2, length, .)`` from z_from to z_to (either way,
    any part of [0, length]). ``x_end``: the state [F, v] at z_from, shape (2, ...) (matrices
    allowed). Returns the steps + 1 nodes and the states there."""
    zs = np.linspace(z_from, z_to, steps + 1)
    h = zs[1] - zs[0]
    # the areas at every node and mid-step, computed once
    zz = np.empty(2 * steps + 1)
    zz[0::2] = zs
    zz[1::2] = 0.5 * (zs[:-1] + zs[1:])
    area = math.pi * radius(shape, r1, r2, length, zz) ** 2
    jw = -1j * np.asarray(omega)
    mass, comp = rho * area, 1 / (modulus * area)  # per unit length
    x = np.array(x_end, dtype=complex)
    out = [x]

    def rhs(i, x):
        return np.stack([jw * mass[i] * x[1], jw * comp[i] * x[0]])

    for n in range(steps):
        k1 = rhs(2 * n, x)
        k2 = rhs(2 * n + 1, x + h / 2 * k1)
        k3 = rhs(2 * n + 1, x + h / 2 * k2)
        k4 = rhs(2 * n + 2, x + h * k3)
        x = x + h / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
        out.append(x)
    return zs, out


def webster_numeric(shape: str, omega, rho: float, modulus, r1: float, r2: float,
                    length: float, steps: int = 400, start: float = 0.0):
    """(A, B, C, D) of any smooth profile by marching Webster's two-port from the tip
    (z = length) back to z = ``start`` (the part of the section from there on) with
    ``steps`` RK4 steps (error O(steps^-4))."""
    omega = np.asarray(omega)  # complex frequencies too (the Cauchy derivative of Z)
    ones, zeros = np.ones_like(omega, dtype=complex), np.zeros_like(omega, dtype=complex)
    # columns: the states reached from [1, 0] and from [0, 1] at the tip
    x = np.array([[ones, zeros], [zeros, ones]])  # x[row][col]
    _, states = webster_march(shape, omega, rho, modulus, r1, r2, length, steps, length,
                              start, x)
    t = states[-1]
    return t[0][0], t[0][1], t[1][0], t[1][1]


def horn(omega, rho, modulus, r1, r2, length, shape, steps: int = WEBSTER_STEPS):
    """Transfer matrix of a section of radius r1 -> r2: closed form for the uniform, conical,
    exponential and catenoidal shapes, the RK4 march (``steps``) for the gaussian one."""
    if shape == "uniform" or r1 == r2:
        return rod(omega, rho, modulus, math.pi * r1 * r1, length)
    if shape == "conical":
        return cone(omega, rho, modulus, r1, r2, length)
    if shape == "exponential":
        fund = _exp_fundamental
    elif shape == "catenoidal":
        fund = catenoid_fundamental
    elif shape in NUMERIC_SHAPES:
        return webster_numeric(shape, omega, rho, modulus, r1, r2, length, steps)
    else:
        raise ValueError(f"no transducer two-port for horn shape {shape!r}")
    # T = Phi(0) Phi(l)^-1
    return phi_ratio(fund(0.0, omega, rho, modulus, r1, r2, length),
                     fund(length, omega, rho, modulus, r1, r2, length))


def matmul(t1, t2):
    a1, b1, c1, d1 = t1
    a2, b2, c2, d2 = t2
    return a1 * a2 + b1 * c2, a1 * b2 + b1 * d2, c1 * a2 + d1 * c2, c1 * b2 + d1 * d2


# --------------------------------------------------------------------------- the model


@dataclass(frozen=True)
class Segment:
    """A passive axisymmetric part of the chain, in the model's own terms (SI).

    Its radius follows ``radius(shape, r1, r2, offset + length, offset + s)`` for s from 0
    (back face) to ``length`` (front face). ``offset`` is 0 for a whole section; ``sub``
    sets it where the front part of a section leaves its shape's family (the gaussian: the
    rest of a Gaussian profile is not a Gaussian that starts at its widest point), so that
    r1 and r2 stay the radii at the two ends of the whole profile.
    """

    label: str
    rho: float
    modulus: complex
    r1: float
    r2: float
    length: float
    shape: str = "uniform"
    inner_radius: float = 0.0
    offset: float = 0.0

    def area_at(self, s):
        r = self.radius_at(s)
        return np.pi * (r * r - self.inner_radius**2)

    def radius_at(self, s):
        s = np.asarray(s, dtype=float)
        return radius(self.shape, self.r1, self.r2, self.offset + self.length,
                      self.offset + s)

    def sub(self, s: float) -> Segment:
        """The part of this segment from s to its front end: a section of the same family
        (uniform, conical, exponential, catenoidal: the front part of a catenoid is the
        catenoid of the same flare g) or, for the gaussian, the same profile from a larger
        offset."""
        if self.shape in NUMERIC_SHAPES and self.r1 != self.r2:
            return replace(self, length=self.length - s, offset=self.offset + s)
        return replace(self, r1=float(self.radius_at(s)), length=self.length - s)

    def transfer(self, omega):
        if self.shape == "uniform" or self.inner_radius > 0:
            area = math.pi * (self.r1**2 - self.inner_radius**2)
            return rod(omega, self.rho, self.modulus, area, self.length)
        if self.shape in NUMERIC_SHAPES and self.r1 != self.r2:
            return webster_numeric(self.shape, omega, self.rho, self.modulus, self.r1,
                                   self.r2, self.offset + self.length, WEBSTER_STEPS,
                                   start=self.offset)
        return horn(omega, self.rho, self.modulus, self.r1, self.r2, self.length, self.shape)

    @property
    def mass(self) -> float:
        length, r1, r2 = self.length, self.r1, self.r2
        if r1 == r2 or self.shape in ("uniform", "conical"):
            vol = math.pi * length * (r1 * r1 + r1 * r2 + r2 * r2) / 3
        elif self.shape == "exponential":
            beta = math.log(r1 / r2) / length
            vol = math.pi * r1 * r1 * (1 - math.exp(-2 * beta * length)) / (2 * beta)
        elif self.shape == "catenoidal":
            # int_0^l cosh^2(g (l - z)) dz = l / 2 + sinh(2 g l) / (4 g)
            g = catenoid_g(r1, r2, length)
            vol = math.pi * r2 * r2 * (0.5 * length + math.sinh(2 * g * length) / (4 * g))
        else:  # smooth profiles without a closed-form volume: 64-point Gauss-Legendre
            x, w = np.polynomial.legendre.leggauss(64)
            s = 0.5 * length * (x + 1)
            vol = 0.5 * length * float(np.sum(w * math.pi * self.radius_at(s) ** 2))
        return self.rho * (vol - math.pi * self.inner_radius**2 * length)


@dataclass(frozen=True)
class Rings:
    """n identical Mason rings (33-bar constants, complex primary constants)."""

    n: int
    thickness: float
    area: float
    rho: float
    s33e: complex
    d33: float
    eps33t: complex
    outer_radius: float
    inner_radius: float

    @property
    def k33_sq(self):
        return self.d33**2 / (self.s33e * self.eps33t)

    @property
    def s33d(self):
        return self.s33e * (1 - self.k33_sq)

    @property
    def modulus(self):
        return 1 / self.s33d  # c33^D of the bar: v^D = sqrt(c/rho)

    @property
    def c0(self):
        return self.eps33t * (1 - self.k33_sq) * self.area / self.thickness

    @property
    def n_ratio(self):
        return self.d33 * self.area / (self.s33e * self.thickness)

    @property
    def vd(self):
        return 1 / np.sqrt(self.rho * self.s33d)

    @property
    def mass(self):
        return self.n * self.rho * self.area * self.thickness

    def ring_map(self, omega):
        """Affine map of one ring: rows F_l, v_l, I as functions of (F_r, v_r, V)."""
        a, b, c, d = rod(omega, self.rho, self.modulus, self.area, self.thickness)
        n_ = self.n_ratio
        c0 = self.c0
        alpha = n_ * n_ / (1j * omega * c0)
        den = 1 - c * alpha
        p1 = c / den
        p2 = (d - c * alpha) / den
        p3 = -c * n_ / den
        one_a = 1 - a
        f_row = (a - one_a * alpha * p1, b + one_a * alpha * (1 - p2), one_a * (n_ - alpha * p3))
        v_row = (p1, p2, p3)
        i_row = (-n_ * p1, n_ * (1 - p2), 1j * omega * c0 - n_ * p3)
        return f_row, v_row, i_row


@dataclass(frozen=True)
class Model:
    """The transducer as the solver sees it. Positions from the back face, metres."""

    back: tuple[Segment, ...]  # back face -> stack (series bolt first, back mass)
    rings: Rings
    front: tuple[Segment, ...]  # stack -> tip (horn sections)
    bolt: Segment | None  # parallel bolt spanning back face -> stack front, else None
    z_back: tuple[float, float, float]  # (R, m, K) of the back load
    z_front: tuple[float, float, float]

    @property
    def stack_start(self) -> float:
        return sum(s.length for s in self.back)

    @property
    def stack_end(self) -> float:
        return self.stack_start + self.rings.n * self.rings.thickness

    @property
    def length(self) -> float:
        return self.stack_end + sum(s.length for s in self.front)

    @property
    def mass(self) -> float:
        m = sum(s.mass for s in self.back) + self.rings.mass + sum(s.mass for s in self.front)
        return m + (self.bolt.mass if self.bolt is not None else 0.0)


def _load(load, omega):
    r, m, k = load
    return r + 1j * omega * m + k / (1j * omega)


def _elastic(mat: ElasticMaterial) -> complex:
    q = mat.q_m
    return mat.youngs_modulus * (1 + (1j / q if q else 0))


def build_model(tr: Transducer) -> Model:
    """Translate the validated transducer config into the solver's parts."""
    st = tr.stack
    pm: PiezoMaterial = st.material
    ro, ri = st.diameter / 2, st.inner_diameter / 2
    rings = Rings(
        n=st.rings,
        thickness=st.thickness,
        area=math.pi * (ro * ro - ri * ri),
        rho=pm.density,
        s33e=pm.s33_e * (1 - (1j / pm.q_m if pm.q_m else 0)),
        d33=pm.d33,
        eps33t=pm.eps33_t_rel * EPS0 * (1 - 1j * pm.tan_delta),
        outer_radius=ro,
        inner_radius=ri,
    )
    back: list[Segment] = []
    if tr.back_mass is not None:
        bm = tr.back_mass
        back.append(Segment("back mass", bm.material.density, _elastic(bm.material),
                            bm.diameter / 2, bm.diameter / 2, bm.length,
                            inner_radius=bm.inner_diameter / 2))
    bolt = None
    if tr.bolt is not None:
        b = tr.bolt
        span = sum(s.length for s in back) + st.rings * st.thickness
        seg = Segment("bolt", b.material.density, _elastic(b.material), b.diameter / 2,
                      b.diameter / 2, b.length or span)
        if b.connection == "series":
            back.insert(0, seg)
        else:
            bolt = Segment(seg.label, seg.rho, seg.modulus, seg.r1, seg.r2, span)
    front = tuple(
        Segment(f"horn {i + 1}", h.material.density, _elastic(h.material), h.diameter / 2,
                h.d_end / 2, h.length, h.shape)
        for i, h in enumerate(tr.horn)
    )
    zb = (tr.back_load.resistance, tr.back_load.mass, tr.back_load.stiffness)
    zf = (tr.front_load.resistance, tr.front_load.mass, tr.front_load.stiffness)
    return Model(tuple(back), rings, front, bolt, zb, zf)


def _fold_front(model: Model, omega):
    """State at the stack's front face per unit tip velocity: (F_B, v_B)."""
    zf = _load(model.z_front, omega)
    f, v = zf + 0 * omega, 1 + 0 * omega
    for seg in reversed(model.front):
        a, b, c, d = seg.transfer(omega)
        f, v = a * f + b * v, c * f + d * v
    return f, v


def _fold_stack(model: Model, omega):
    """Affine maps from (F_B, v_B, V) at the stack front to F, v at the back face, and I."""
    one = np.ones_like(omega, dtype=complex)
    zero = np.zeros_like(omega, dtype=complex)
    F = [one, zero, zero]
    v = [zero, one, zero]
    cur = [zero, zero, zero]
    f_row, v_row, i_row = model.rings.ring_map(omega)
    for _ in range(model.rings.n):
        nF = [f_row[0] * F[s] + f_row[1] * v[s] for s in range(3)]
        nv = [v_row[0] * F[s] + v_row[1] * v[s] for s in range(3)]
        for s in range(3):
            cur[s] = cur[s] + i_row[0] * F[s] + i_row[1] * v[s]
        nF[2] = nF[2] + f_row[2]
        nv[2] = nv[2] + v_row[2]
        cur[2] = cur[2] + i_row[2]
        F, v = nF, nv
    for seg in reversed(model.back):
        a, b, c, d = seg.transfer(omega)
        F, v = [a * F[s] + b * v[s] for s in range(3)], [c * F[s] + d * v[s] for s in range(3)]
    return F, v, cur


def _solve_chunk(model: Model, omega, voltage=1.0, tip_force=0.0):
    """Solve the transducer at angular frequencies ``omega`` for a drive voltage and an
    external force pressing on the tip (N, towards the back face).

    Returns the current I, tip velocity, back-face velocity, the stack's share of the force
    at the stack front and the velocity there.
    """
    fh, vh = _fold_front(model, omega)
    if tip_force:
        # the tip force is carried through the horn by the matrix's first column
        fx, vx = tip_force + 0 * omega, 0 * omega
        for seg in reversed(model.front):
            a_, b_, c_, d_ = seg.transfer(omega)
            fx, vx = a_ * fx + b_ * vx, c_ * fx + d_ * vx
    else:
        fx = vx = 0.0
    (fF, fv, f1), (vF, vv, v1), (iF, iv, i1) = _fold_stack(model, omega)
    zb = _load(model.z_back, omega)
    if model.bolt is None:
        den = (fF + zb * vF) * fh + (fv + zb * vv) * vh
        a = -((fF + zb * vF) * fx + (fv + zb * vv) * vx + (f1 + zb * v1) * voltage) / den
        x = a * fh + fx
    else:
        ab, bb, cb, db = model.bolt.transfer(omega)
        m11 = vF + cb
        m12 = vv * vh - cb * fh - db * vh
        m21 = fF - ab - zb * cb
        m22 = fv * vh + ab * fh + bb * vh + zb * (cb * fh + db * vh)
        r1 = -v1 * voltage - vv * vx + cb * fx + db * vx
        r2 = -f1 * voltage - fv * vx - ab * fx - bb * vx - zb * (cb * fx + db * vx)
        det = m11 * m22 - m12 * m21
        x = (r1 * m22 - m12 * r2) / det
        a = (m11 * r2 - m21 * r1) / det
    vb = a * vh + vx
    current = iF * x + iv * vb + i1 * voltage
    v_back = vF * x + vv * vb + v1 * voltage
    return current, a, v_back, x, vb


def port_admittance(model: Model, freq):
    """The transducer as an electro-mechanical two-port at the tip, per frequency.

    Returns (y11, y12, y21, y22): I = y11 V + y12 F, v_tip = y21 V + y22 F, with F the force
    pressing on the tip towards the back face. Reciprocity: y12 = -y21.
    """
    om = 2 * np.pi * np.asarray(freq, dtype=float)
    i_v, vt_v, *_ = _solve_chunk(model, om, 1.0, 0.0)
    i_f, vt_f, *_ = _solve_chunk(model, om, 0.0, 1.0)
    return i_v, i_f, vt_v, vt_f


def response(model: Model, freq) -> dict[str, np.ndarray]:
    """Electrical input impedance and velocities per volt on a frequency array (Hz)."""
    freq = np.asarray(freq, dtype=float)
    shape = freq.shape
    flat = freq.ravel()
    out = {k: np.empty(flat.size, dtype=complex) for k in ("z", "v_tip", "v_back")}
    for lo in range(0, flat.size, CHUNK):
        om = 2 * np.pi * flat[lo:lo + CHUNK]
        cur, vt, vbk, _, _ = _solve_chunk(model, om)
        out["z"][lo:lo + CHUNK] = 1 / cur
        out["v_tip"][lo:lo + CHUNK] = vt
        out["v_back"][lo:lo + CHUNK] = vbk
    return {k: v.reshape(shape) for k, v in out.items()}


def impedance(model: Model, freq):
    """Complex electrical input impedance Z(f), ohm."""
    return response(model, freq)["z"]


# --------------------------------------------------------------------------- mode shape


def _sample_segment(seg: Segment, omega, f2, v2, npts):
    s = np.linspace(0.0, seg.length, npts)
    fs, vs = np.empty(npts, complex), np.empty(npts, complex)
    for i, si in enumerate(s):
        if si >= seg.length:
            fs[i], vs[i] = f2, v2
            continue
        a, b, c, d = seg.sub(si).transfer(omega)
        fs[i], vs[i] = a * f2 + b * v2, c * f2 + d * v2
    return s, fs, vs


def mode_shape(model: Model, f: float, npts: int = 40):
    """Axial displacement, force and stress along the main path at frequency f, per volt.

    Returns positions from the back face (m), complex displacement (m/V), force (N/V,
    compressive positive) and stress (Pa/V, tensile positive); the parallel bolt is not on
    the main path (it shares only its end points with it).
    """
    om = 2 * np.pi * f
    om_a = np.array([om])
    _, a, _, x, vb = (np.ravel(q)[0] for q in _solve_chunk(model, om_a))
    zpos, disp, force, area = [], [], [], []
    # front chain, from the tip backwards
    fstate, vstate = _load(model.z_front, om) * a, a
    starts = model.stack_end + np.cumsum([0.0] + [s.length for s in model.front])
    pieces = []
    for seg, z0 in zip(reversed(model.front), reversed(starts[:-1])):
        s, fs, vs = _sample_segment(seg, om, fstate, vstate, npts)
        pieces.append((z0 + s, fs, vs, seg.area_at(s)))
        fstate, vstate = fs[0], vs[0]
    # stack: ring by ring, from the front
    r = model.rings
    fr_, vr_ = x, vb
    n_ = r.n_ratio
    alpha = n_ * n_ / (1j * om * r.c0)
    a_, b_, c_, d_ = rod(om, r.rho, r.modulus, r.area, r.thickness)
    for i in reversed(range(r.n)):
        z0 = model.stack_start + i * r.thickness
        vl = (c_ * fr_ + (d_ - c_ * alpha) * vr_ - c_ * n_) / (1 - c_ * alpha)
        fe = n_ + alpha * (vr_ - vl)
        s = np.linspace(0, r.thickness, npts)
        fs, vs = np.empty(npts, complex), np.empty(npts, complex)
        for j, sj in enumerate(s):
            ra, rb, rc, rd = rod(om, r.rho, r.modulus, r.area, r.thickness - sj)
            fs[j] = ra * (fr_ - fe) + rb * vr_ + fe
            vs[j] = rc * (fr_ - fe) + rd * vr_
        pieces.append((z0 + s, fs, vs, np.full(npts, r.area)))
        fr_, vr_ = fs[0], vs[0]
    z0 = model.stack_start
    for seg in reversed(model.back):
        z0 -= seg.length
        s, fs, vs = _sample_segment(seg, om, fr_, vr_, npts)
        pieces.append((z0 + s, fs, vs, seg.area_at(s)))
        fr_, vr_ = fs[0], vs[0]
    for zz, fs, vs, ar in reversed(pieces):
        zpos.append(zz)
        force.append(fs)
        disp.append(vs / (1j * om))
        area.append(ar)
    zpos = np.concatenate(zpos)
    disp = np.concatenate(disp)
    force = np.concatenate(force)
    stress = -force / np.concatenate(area)
    return zpos, disp, force, stress


def nodal_planes(z, disp):
    """Positions where the displacement in phase with the tip changes sign (linear refine)."""
    tip = disp[-1]
    w = np.real(disp * np.conj(tip)) / abs(tip)
    out = []
    for i in range(len(w) - 1):
        if w[i] == 0.0 and (i == 0 or w[i - 1] != 0.0):
            out.append(float(z[i]))
        elif w[i] * w[i + 1] < 0:
            t = w[i] / (w[i] - w[i + 1])
            out.append(float(z[i] + t * (z[i + 1] - z[i])))
    return out


# --------------------------------------------------------------------------- analysis


@dataclass
class ImpedanceResult:
    """Result of ``analyze``: arrays on the frequency grid, the mode shape, and figures."""

    frequency_hz: np.ndarray
    z: np.ndarray
    v_tip: np.ndarray  # m/s per V
    position_m: np.ndarray
    displacement: np.ndarray  # m per V at resonance, complex
    stress: np.ndarray  # Pa per V, tensile positive
    figures: dict[str, float | list | str] = field(default_factory=dict)  # computed only
    status: int = 0  # result.MESSAGES["impedance"]
    message: str = "ok"

    def summary(self) -> dict:
        """The computed figures, and the paper's Fig. 4 and Table 4 values in ``paper``."""
        out = dict(self.figures)
        out["paper"] = paper.block("impedance")
        return out

    def at_voltage(self, peak_voltage: float) -> ImpedanceResult:
        """The same transducer driven at another voltage amplitude: the model is linear, so
        only the drive figures change (tip amplitude ~ V, power ~ V^2). Lets a sweep over the
        drive share one solve between all its cases."""
        figs = dict(self.figures)
        v0 = figs["drive_voltage_v"]
        figs["drive_voltage_v"] = peak_voltage
        figs["tip_amplitude_m"] = figs["tip_displacement_per_volt_m_v"] * peak_voltage
        figs["electrical_power_w"] = self.figures["electrical_power_w"] * (peak_voltage / v0) ** 2
        if "peak_stress_pa" in figs:  # stress ~ V, so the margin ~ 1/V
            figs["peak_stress_pa"] = self.figures["peak_stress_pa"] * peak_voltage / v0
            figs["stress_margin"] = self.figures["stress_margin"] * v0 / peak_voltage
        return ImpedanceResult(self.frequency_hz, self.z, self.v_tip, self.position_m,
                               self.displacement, self.stress, figs, self.status, self.message)


#: config paths that change only the drive level, not the electro-acoustic model
DRIVE_LEVEL_PATHS = ("drive.voltage", "drive.voltage_kind")


def _value_and_slope(model: Model, f: float, kind: str):
    """Z(w) (kind 'z') or Y(w) = I/V (kind 'y') per volt at a real f (Hz), and its w-derivative.

    The model is analytic in w, so the derivative is a Cauchy integral over a small circle in
    the complex plane (8 points): no cancellation of nearly equal values, no step to tune.
    The function differentiated is the one that is regular there (Z near a zero of Z, Y near
    a zero of Y); the radius, 1e-7 w, stays well inside the distance w / 2Q to the nearest
    pole.
    """
    om = 2 * math.pi * f
    r = 1e-7 * om
    ring = np.exp(2j * np.pi * np.arange(8) / 8)
    cur = _solve_chunk(model, np.concatenate([[om], om + r * ring]))[0]
    w = cur if kind == "y" else 1 / cur
    return w[0], np.mean(w[1:] * np.conj(ring)) / r


def _distinct_sorted(f: np.ndarray) -> np.ndarray:
    """The values of ``f`` (no NaN among them) sorted, each once: ``np.unique(f)`` without the
    import of ``numpy.ma`` that np.unique makes (a fifth of the impedance command's own run
    time)."""
    f = np.sort(f)
    keep = np.ones(f.shape, dtype=bool)
    keep[1:] = f[1:] != f[:-1]
    return f[keep]


def _extremum(model: Model, f_grid, vals, i, kind: str) -> float:
    """Refine the minimum of |Z| (kind 'z') or of |Y| (kind 'y') bracketed by grid point i.

    Root of d|W|^2/dw = 2 Re(conj(W) W') for W = Z or Y, found by Brent's method to 1e-13 relative:
    limited neither by the grid nor by the sqrt(eps) floor of minimizing values.
    """

    def slope(f):
        w, dw = _value_and_slope(model, f, kind)
        return float(np.real(np.conj(w) * dw))

    lo = f_grid[max(i - 1, 0)]
    hi = f_grid[min(i + 1, len(f_grid) - 1)]
    s_lo, s_hi = slope(lo), slope(hi)
    if s_lo < 0 < s_hi:
        return float(bracketed_root(slope, lo, hi, xtol=1e-13 * hi, rtol=4 * np.finfo(float).eps))
    return float(f_grid[i])  # the minimum sits on the band edge: reported by the caller


def _zoom(model, f_grid, vals_fn, i, n):
    lo = f_grid[max(i - 2, 0)]
    hi = f_grid[min(i + 2, len(f_grid) - 1)]
    fine = np.linspace(lo, hi, n)
    v = vals_fn(fine)
    j = int(np.argmin(v))
    return fine, v, j


def analyze(cfg: DrillConfig) -> ImpedanceResult:
    """The transducer's impedance curve, resonance, coupling, Q, mode shape and drive figures.

    docs/model.md section 1 (eq. 1 and Mason's model); pure: config in, result out.

    Parameters
    ----------
    cfg : DrillConfig
        A validated config; ``transducer``, ``drive`` and ``simulation.impedance`` are used.

    Returns
    -------
    ImpedanceResult
        Status 0, or 1 when the resonance or antiresonance is not inside
        ``drive.frequency_band``; ``summary()`` gives ``resonance_hz``, ``q_m``,
        ``tip_amplitude_m`` and the other figures of ``udrill impedance``.

    Raises
    ------
    ValueError
        When the model gives a non-finite impedance (extreme dimensions or constants).
    """
    model = build_model(cfg.transducer)
    st = cfg.simulation.impedance
    lo, hi = cfg.drive.frequency_band
    grid = np.linspace(lo, hi, st.n_points)
    with np.errstate(all="ignore"):
        z = impedance(model, grid)
    if not np.all(np.isfinite(z)):
        bad = grid[~np.isfinite(z)][0]
        raise ValueError(f"the model gives a non-finite impedance (first at {bad:.6g} Hz): "
                         "check for extreme dimensions or constants")
    absz = np.abs(z)
    msgs = []

    def absz_at(f):
        return float(np.abs(impedance(model, np.array([f]))[0]))

    i_r = int(np.argmin(absz))
    extra = []
    if st.refine_points:
        fine, v, j = _zoom(model, grid, lambda f: np.abs(impedance(model, f)), i_r,
                           st.refine_points)
        extra.append(fine)
        f_r = _extremum(model, fine, v, j, "z")
    else:
        f_r = _extremum(model, grid, absz, i_r, "z")
    above = grid > f_r
    if not above.any():
        msgs.append("antiresonance above the band")
        f_a = math.nan
    else:
        idx = np.nonzero(above)[0]
        i_a = int(idx[np.argmax(absz[idx])])
        if st.refine_points:
            fine, v, j = _zoom(model, grid, lambda f: 1 / np.abs(impedance(model, f)), i_a,
                               st.refine_points)
            extra.append(fine)
            f_a = _extremum(model, fine, v, j, "y")
        else:
            f_a = _extremum(model, grid, 1 / absz, i_a, "y")
        if i_a == len(grid) - 1:
            msgs.append("|Z| max at the band edge: widen drive.frequency_band")
    if i_r in (0, len(grid) - 1):
        msgs.append("|Z| min at the band edge: widen drive.frequency_band")

    freq = _distinct_sorted(np.concatenate([grid, *extra, [f_r], [f_a] if math.isfinite(f_a)
                                            else []]))
    resp = response(model, freq)
    zmin = absz_at(f_r)
    zmax = absz_at(f_a) if math.isfinite(f_a) else math.nan
    k_eff = math.sqrt(1 - (f_r / f_a) ** 2) if math.isfinite(f_a) and f_a > f_r else math.nan
    q_m, f_s = _q_from_conductance(model, f_r, freq)
    bvd = bvd_equivalent(model, f_s, q_m)

    f_drive = cfg.drive.frequency or f_r
    at = response(model, np.array([f_drive]))
    vt, vbk, zd = at["v_tip"][0], at["v_back"][0], at["z"][0]
    om = 2 * math.pi * f_drive
    tip_per_volt = abs(vt) / om
    vp = cfg.drive.peak_voltage
    zpos, disp, _, stress = mode_shape(model, f_r, st.mode_points)
    nodes = nodal_planes(zpos, disp)
    figures = {
        "resonance_hz": f_r,
        "antiresonance_hz": f_a,
        "series_resonance_hz": f_s,
        "min_impedance_ohm": zmin,
        "max_impedance_ohm": zmax,
        "k_eff": k_eff,
        "q_m": q_m,
        "drive_frequency_hz": f_drive,
        "drive_voltage_v": vp,
        "tip_velocity_per_volt_m_s_v": abs(vt),
        "tip_displacement_per_volt_m_v": tip_per_volt,
        "tip_amplitude_m": tip_per_volt * vp,
        "electrical_power_w": 0.5 * vp * vp * float(np.real(1 / zd)),
        # the paper's measured tip amplitude (section 3), so the name says 22 um
        "voltage_for_22um_v": paper.value("tip_amplitude_m") / tip_per_volt,
        "horn_gain": abs(vt) / abs(vbk) if abs(vbk) > 0 else math.inf,
        "nodal_plane_m": nodes[0] if nodes else math.nan,
        "nodal_planes_m": nodes,
        "clamped_capacitance_f": float(np.real(model.rings.c0)) * model.rings.n,
        "length_m": model.length,
        "mass_kg": model.mass,
        **bvd,
        **stress_margin(cfg.transducer, zpos, stress, vp),
    }
    status = 1 if msgs else 0
    return ImpedanceResult(
        frequency_hz=freq, z=resp["z"], v_tip=resp["v_tip"], position_m=zpos,
        displacement=disp, stress=stress, figures=figures,
        status=status, message=result.message("impedance", status, "; ".join(msgs)),
    )


def bvd_equivalent(model: Model, f_s: float, q_m: float) -> dict:
    """Butterworth-Van Dyke equivalent of the working mode and its image at the horn tip
    (docs/model.md section 5.1, (M37), (M38)).

    From the full model at the series resonance f_s (the conductance peak), where the motional
    branch is purely resistive: ``C0 = Im Y(f_s) / w_s``, ``R1 = 1 / Re Y(f_s)``; from the
    mechanical Q of the conductance, ``L1 = Q R1 / w_s`` and ``C1 = 1 / (w_s^2 L1)``.  The force
    factor Phi (N/V) between the voltage and the tip's modal coordinate follows from the tip
    velocity per volt at f_s, ``v_tip / V = 1 / (Phi R1)``; the modal mass, stiffness and
    damping of the tip are ``Phi^2 L1``, ``Phi^2 / C1`` and ``Phi^2 R1``.  NaN where the mode
    has no finite Q."""
    names = ("bvd_c0_f", "bvd_r1_ohm", "bvd_l1_h", "bvd_c1_f", "force_factor_n_v",
             "modal_mass_kg", "modal_stiffness_n_m", "modal_damping_n_s_m")
    if not (math.isfinite(q_m) and q_m > 0):
        return dict.fromkeys(names, math.nan)
    w = 2 * math.pi * f_s
    r = response(model, np.array([f_s]))
    y = 1 / complex(r["z"][0])
    c0 = y.imag / w
    r1 = 1 / y.real
    l1 = q_m * r1 / w
    c1 = 1 / (w * w * l1)
    phi = 1 / (r1 * abs(complex(r["v_tip"][0])))
    return dict(zip(names, (c0, r1, l1, c1, phi, phi * phi * l1, phi * phi / c1,
                            phi * phi * r1)))


def bvd_impedance(figures: dict, freq) -> np.ndarray:
    """Electrical impedance (ohm) of the BVD equivalent in ``figures`` at ``freq`` (Hz)."""
    w = 2 * np.pi * np.asarray(freq, dtype=float)
    motional = (figures["bvd_r1_ohm"] + 1j * w * figures["bvd_l1_h"]
                + 1 / (1j * w * figures["bvd_c1_f"]))
    return 1 / (1j * w * figures["bvd_c0_f"] + 1 / motional)


def stress_margin(tr: Transducer, position_m, stress_per_volt, peak_voltage: float) -> dict:
    """The peak stress of the metal parts at the drive voltage, and the stress margin.

    ``stress_margin`` is the smallest, over the metal parts whose material gives a
    ``fatigue_strength``, of that strength over the part's peak |stress| amplitude at
    resonance (the mode shape, docs/model.md section 1.5): below 1 the design is past it.
    ``stress_margin_part`` names the part that sets it. The ceramic rings are left out (their
    limit depends on the bolt's prestress, which the model does not carry), and so is a metal
    with no known strength; NaN when no part has one.
    """
    z = np.asarray(position_m, float)
    amp = np.abs(np.asarray(stress_per_volt)) * peak_voltage
    parts, at = [], 0.0
    if tr.back_mass is not None:
        parts.append(("back_mass", tr.back_mass.material, at, at + tr.back_mass.length))
        at += tr.back_mass.length
    at += tr.stack.rings * tr.stack.thickness
    for i, h in enumerate(tr.horn):
        parts.append((f"horn[{i}]", h.material, at, at + h.length))
        at += h.length
    peak, margin, where = 0.0, math.inf, ""
    for name, mat, lo, hi in parts:
        sel = (z >= lo - 1e-12) & (z <= hi + 1e-12)
        if not np.any(sel):
            continue
        top = float(np.max(amp[sel]))
        peak = max(peak, top)
        strength = getattr(mat, "fatigue_strength", None)
        if strength and top > 0 and strength / top < margin:
            margin, where = strength / top, name
    return {"peak_stress_pa": peak, "stress_margin": margin if where else math.nan,
            "stress_margin_part": where}


def _q_from_conductance(model: Model, f_r: float, freq) -> tuple[float, float]:
    """Q_m = f_s / (f2 - f1), f_s the conductance peak, f1, f2 where G = G_max / 2."""

    def g(f):
        return float(np.real(1 / impedance(model, np.array([f]))[0]))

    f_s, g_neg, _ = bounded_minimum(lambda f: -g(f), f_r * 0.99, f_r * 1.01, xatol=1e-9 * f_r)
    gmax = -g_neg
    if not (gmax > 0 and math.isfinite(gmax)):
        return math.inf, f_s
    half = gmax / 2

    def edge(direction):
        step = f_s * 1e-5
        f = f_s
        for _ in range(200):
            f_next = f + direction * step
            if g(f_next) < half:
                a, b = sorted((f, f_next))
                return bracketed_root(lambda q: g(q) - half, a, b, xtol=1e-10 * f_s)
            f, step = f_next, step * 1.5
        return math.nan

    f1, f2 = edge(-1), edge(+1)
    if not (math.isfinite(f1) and math.isfinite(f2)):
        return math.nan, f_s
    return f_s / (f2 - f1), f_s
