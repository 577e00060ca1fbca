"""Pydantic models of the drill's parts, loaded from YAML.

Every dimensional field accepts an SI number or a string with units (``"22 um"``); every
model forbids unknown keys, so a typo is an error naming its dotted path. Materials and rocks
are referred to by name from the libraries in ``ultradrill_cli/data`` and may be overridden
field by field with ``{base: NAME, field: value}``.
"""

from __future__ import annotations

import copy
import math
import reprlib
import typing
from functools import lru_cache
from pathlib import Path
from typing import Annotated, Any, Literal

import yaml
from pydantic import (
    AfterValidator,
    BaseModel,
    ConfigDict,
    Field,
    ValidationError,
    ValidationInfo,
    field_validator,
    model_validator,
)

from . import packaged
from .units import (
    KINDS,
    Acceleration,
    Compliance,
    Damping,
    Density,
    Force,
    Frequency,
    Length,
    Mass,
    Number,
    PiezoCharge,
    Pressure,
    Stiffness,
    Time,
    Velocity,
    Voltage,
    quantity,
)

EPS0 = 8.8541878128e-12  # F/m, vacuum permittivity (CODATA 2018)

GRAVITY = {"earth": 9.80665, "moon": 1.62, "mars": 3.71, "zero": 0.0}


class ConfigError(Exception):
    """A config that cannot be used: a list of (dotted path, given, expected) rows."""

    def __init__(self, rows: list[tuple[str, str, str]], title: str = "invalid config"):
        self.rows = rows
        self.title = title
        super().__init__(self.format())

    def __reduce__(self):
        # picklable (joblib's workers send it back)
        return (ConfigError, (self.rows, self.title))

    def format(self) -> str:
        lines = [self.title + ":"]
        for path, given, expected in self.rows:
            lines.append(f"  {path}: given {given}; expected {expected}")
        return "\n".join(lines)


class Strict(BaseModel):
    model_config = ConfigDict(extra="forbid", validate_default=True, frozen=True,
                              allow_inf_nan=False)


Positive = Field(gt=0)
NonNegative = Field(ge=0)


# --------------------------------------------------------------------------- materials


class ElasticMaterial(Strict):
    """An isotropic elastic solid with a mechanical quality factor (loss through E(1 + j/Q))."""

    name: str = ""
    kind: Literal["elastic"] = "elastic"
    density: Annotated[Density, Positive]
    youngs_modulus: Annotated[Pressure, Positive]
    poisson_ratio: Annotated[Number, Field(gt=-1, lt=0.5)] = 0.3
    q_m: Annotated[Number, Field(gt=0)] | None = Field(None, description="null: lossless")
    fatigue_strength: Annotated[Pressure, Positive] | None = Field(
        None, description="fully reversed stress amplitude the metal stands for 1e7 or more "
        "cycles (a 16 kHz horn makes 1e7 in about 10 minutes); null: not known")
    sources: dict[str, str] = {}

    @property
    def sound_speed(self) -> float:
        """Bar (thin-rod) wave speed sqrt(E / rho), m/s."""
        return math.sqrt(self.youngs_modulus / self.density)


class PiezoMaterial(Strict):
    """A poled ceramic in the 33-bar (length-extensional) mode; losses on primary constants."""

    name: str = ""
    kind: Literal["piezo"] = "piezo"
    density: Annotated[Density, Positive]
    s33_e: Annotated[Compliance, Positive]
    d33: Annotated[PiezoCharge, Positive]
    eps33_t_rel: Annotated[Number, Field(gt=1)]
    k33: Annotated[Number, Field(gt=0, lt=1)] | None = None
    q_m: Annotated[Number, Field(gt=0)] | None = Field(None, description="null: lossless")
    tan_delta: Annotated[Number, Field(ge=0, lt=1)] = 0.0
    poisson_ratio: Annotated[Number, Field(gt=-1, lt=0.5)] = 0.31
    sources: dict[str, str] = {}

    @model_validator(mode="after")
    def _coupling_below_one(self):
        if self.d33**2 >= self.s33_e * self.eps33_t_rel * EPS0:
            raise ValueError(
                "d33^2 >= s33_e * eps33_t: coupling k33 >= 1 (not a physical ceramic)"
            )
        return self

    @property
    def k33_from_constants(self) -> float:
        """k33 = d33 / sqrt(s33^E eps33^T)."""
        return self.d33 / math.sqrt(self.s33_e * self.eps33_t_rel * EPS0)


@lru_cache(maxsize=1)
def material_library() -> dict[str, dict]:
    return packaged.yaml_data("materials.yaml")


@lru_cache(maxsize=1)
def rock_library() -> dict[str, dict]:
    return {name[len("rocks/"): -len(".yaml")]: packaged.yaml_data(name)
            for name in packaged.names("rocks")}


def _rock_key(name: str) -> str:
    return name.strip().lower().replace(" ", "-").replace("_", "-")


def rocks_by_hardness(names) -> list:
    """Rock names softest first, by the library rock's uniaxial compressive strength (the
    paper's Table 5 drillability grades give the same order but tie: melaleuca stone and
    marble are both 5). Names that are not library rocks follow, in their order."""
    lib = rock_library()

    def strength(name):
        try:
            return float(lib[_rock_key(name)]["compressive_strength"])
        except (AttributeError, KeyError, TypeError, ValueError):
            return None

    known = [n for n in names if strength(n) is not None]
    return sorted(known, key=strength) + [n for n in names if strength(n) is None]


def _resolve_named(value: Any, library: dict[str, dict], what: str, keyfn=lambda s: s) -> Any:
    """A name, or {base: name, overrides...}, becomes a full mapping from the library."""
    if isinstance(value, str):
        key = keyfn(value)
        if key not in library:
            raise ValueError(
                f"unknown {what} {value!r}; known: {', '.join(sorted(library))}"
            )
        data = copy.deepcopy(library[key])
        data.setdefault("name", key)
        return data
    if isinstance(value, dict) and "base" in value:
        if not isinstance(value["base"], str):
            raise ValueError(f"base must name a library {what}, got {value['base']!r}")
        base = _resolve_named(value["base"], library, what, keyfn)
        over = {k: v for k, v in value.items() if k != "base"}
        # an overridden value no longer comes from the library's source or rule (its
        # published range still describes the rock type)
        for book in ("sources", "rules"):
            if book not in over and isinstance(base.get(book), dict):
                for k in over:
                    base[book].pop(k, None)
        base.update(over)
        return base
    return value


def _material(kind):
    def check(v):
        v = _resolve_named(v, material_library(), "material")
        if isinstance(v, dict) and v.get("kind", kind) != kind:
            raise ValueError(f"material {v.get('name', '?')!r} is {v.get('kind')}, need {kind}")
        return v

    return check


class Part(Strict):
    @field_validator("material", mode="before", check_fields=False)
    @classmethod
    def _lookup_material(cls, v):
        return _material("elastic")(v)


# --------------------------------------------------------------------------- transducer


class Bolt(Part):
    """Pretension bolt. ``parallel``: tied at the back face and at the stack/horn interface,
    in parallel with back mass and stack (as built). ``series``: a separate rod behind the
    back mass, as the paper's network (Fig. 3) has it."""

    material: ElasticMaterial = "steel_45"  # type: ignore[assignment]
    diameter: Annotated[Length, Positive] = 0.008
    length: Annotated[Length, Positive] | None = Field(
        None, description="series: the rod's length; parallel: defaults to the span it ties"
    )
    connection: Literal["parallel", "series"] = "parallel"


class BackMass(Part):
    material: ElasticMaterial = "steel_45"  # type: ignore[assignment]
    length: Annotated[Length, Positive]
    diameter: Annotated[Length, Positive]
    inner_diameter: Annotated[Length, NonNegative] = 0.0

    @model_validator(mode="after")
    def _hole(self):
        if self.inner_diameter >= self.diameter:
            raise ValueError("inner_diameter must be smaller than diameter")
        return self


class Stack(Strict):
    """Ceramic rings: electrically in parallel, mechanically in series, driven in phase."""

    material: PiezoMaterial = "pzt8"  # type: ignore[assignment]
    rings: Annotated[int, Field(ge=1, le=64)] = 4
    thickness: Annotated[Length, Positive]
    diameter: Annotated[Length, Positive]
    inner_diameter: Annotated[Length, NonNegative] = 0.0
    electrode_thickness: Annotated[Length, NonNegative] = 0.0002

    @field_validator("material", mode="before")
    @classmethod
    def _lookup(cls, v):
        return _material("piezo")(v)

    @model_validator(mode="after")
    def _hole(self):
        if self.inner_diameter >= self.diameter:
            raise ValueError("inner_diameter must be smaller than diameter")
        return self


class HornSection(Part):
    """One horn section: uniform, conical, exponential or catenoidal (closed-form two-ports),
    or gaussian (Webster's two-port marched numerically)."""

    shape: Literal["uniform", "conical", "exponential", "catenoidal", "gaussian"] = "uniform"
    material: ElasticMaterial = "ti6al4v"  # type: ignore[assignment]
    length: Annotated[Length, Positive]
    diameter: Annotated[Length, Positive] = Field(description="diameter at the back end")
    diameter_end: Annotated[Length, Positive] | None = Field(
        None, description="diameter at the front end (conical, exponential, catenoidal, "
        "gaussian)"
    )

    @model_validator(mode="after")
    def _ends(self):
        if self.shape == "uniform" and self.diameter_end not in (None, self.diameter):
            raise ValueError("a uniform section has one diameter; use shape: conical")
        if self.shape != "uniform" and self.diameter_end is None:
            raise ValueError(f"a {self.shape} section needs diameter_end")
        if self.shape == "catenoidal" and self.diameter_end > self.diameter:
            raise ValueError("a catenoidal section narrows towards the tip: diameter_end "
                             f"({self.diameter_end:g} m) must not exceed diameter "
                             f"({self.diameter:g} m)")
        return self

    @property
    def d_end(self) -> float:
        return self.diameter if self.diameter_end is None else self.diameter_end


class Load(Strict):
    """A lumped mechanical load on a face: Z = R + j w m + K / (j w)."""

    resistance: Annotated[Damping, NonNegative] = 0.0
    mass: Annotated[Mass, NonNegative] = 0.0
    stiffness: Annotated[Stiffness, NonNegative] = 0.0


class Transducer(Strict):
    bolt: Bolt | None = None
    back_mass: BackMass | None = None
    stack: Stack
    horn: list[HornSection] = []
    back_load: Load = Load()
    front_load: Load = Load()


class Drive(Strict):
    voltage: Annotated[Voltage, Positive] = Field(138.0, description="drive voltage amplitude")
    voltage_kind: Literal["peak", "rms"] = "peak"
    frequency: Annotated[Frequency, Positive] | None = Field(
        None, description="drive frequency; null: at the computed resonance"
    )
    frequency_band: tuple[Annotated[Frequency, Positive], Annotated[Frequency, Positive]] = (
        14000.0,
        18500.0,
    )

    @model_validator(mode="after")
    def _band(self):
        lo, hi = self.frequency_band
        if not lo < hi:
            raise ValueError(f"frequency_band must be [low, high] with low < high, got {lo}, {hi}")
        return self

    @property
    def peak_voltage(self) -> float:
        return self.voltage * (math.sqrt(2.0) if self.voltage_kind == "rms" else 1.0)


# --------------------------------------------------------------------------- impact chain


class FreeMass(Strict):
    mass: Annotated[Mass, Positive] = 0.005
    alpha1: Annotated[Number, Field(ge=0, le=1, description="restitution block-horn")] = 0.7
    alpha2: Annotated[Number, Field(ge=0, le=1, description="restitution block-stem")] = 0.9


class Stem(Part):
    material: ElasticMaterial = "steel_45"  # type: ignore[assignment]
    diameter: Annotated[Length, Positive] = 0.006
    length: Annotated[Length, Positive] = 0.1
    mass: Annotated[Mass, Positive] | None = Field(None, description="null: from length, diameter")
    spring_force: Annotated[Force, NonNegative] = 0.0
    model: Literal["rigid", "elastic"] = Field(
        "rigid", description="udrill impact: rigid (a rigid body, eq. 15 at the block's "
        "impacts) or elastic (a 1-D rod carrying stress waves, docs/model.md 5.7.3)")
    damping: Literal["material", "none"] = Field(
        "material", description="the elastic stem's material damping: material (its "
        "vibration decays with the material's q_m, on the lattice; docs/model.md 5.7.5) or "
        "none (lossless)")

    @property
    def mass_kg(self) -> float:
        if self.mass is not None:
            return self.mass
        return self.material.density * math.pi * self.diameter**2 / 4 * self.length


ROCK_PROPERTIES = ("density", "youngs_modulus", "poisson_ratio", "compressive_strength",
                   "tensile_strength", "failure_strain")


def _published_range(v: tuple[float, float]) -> tuple[float, float]:
    low, high = v
    if not low <= high:
        raise ValueError(f"[low, high] with low <= high, got [{low}, {high}]")
    if not low > 0:
        raise ValueError(f"a positive range (every rock property is positive), got low = {low}")
    return v


class Rock(Strict):
    name: str = ""
    density: Annotated[Density, Positive]
    youngs_modulus: Annotated[Pressure, Positive]
    poisson_ratio: Annotated[Number, Field(gt=-1, lt=0.5)]
    compressive_strength: Annotated[Pressure, Positive]
    tensile_strength: Annotated[Pressure, Positive]
    failure_strain: Annotated[Number, Field(gt=0)] | None = None
    drillability: str | None = None
    measured_rate_mm_min: Annotated[Number, Field(gt=0)] | None = None
    sources: dict[str, str] = {}
    ranges: dict[str, Annotated[tuple[Number, Number], AfterValidator(_published_range)]] = Field(
        {}, description="property -> [low, high], SI: the published range of the rock type "
        "that the value was taken from (the library's rule, docs/calibration.md)")
    rules: dict[str, Literal["paper", "middle", "typical"]] = Field(
        {}, description="property -> which rule gave the value: paper (the paper's table), "
        "middle (of the range), typical (the source's typical value)")

    @field_validator("drillability", mode="before")
    @classmethod
    def _str(cls, v):
        return None if v is None else str(v)

    @field_validator("ranges", "rules")
    @classmethod
    def _properties(cls, v, info: ValidationInfo):
        unknown = [k for k in v if k not in ROCK_PROPERTIES]
        if unknown:
            raise ValueError(f"keys among {', '.join(ROCK_PROPERTIES)}; {unknown[0]!r} is not "
                             "a numeric rock property")
        nu = v.get("poisson_ratio") if info.field_name == "ranges" else None
        if nu is not None and not nu[1] < 0.5:
            raise ValueError(f"poisson_ratio: a range below 0.5, got high = {nu[1]}")
        return v


def _gravity(v):
    if isinstance(v, str) and v.strip().lower() in GRAVITY:
        return GRAVITY[v.strip().lower()]
    return v


class Environment(Strict):
    gravity: Annotated[Acceleration, Field(ge=0)] = Field(
        9.80665, description="m/s^2 or earth | moon | mars | zero"
    )
    preload: Annotated[Force, NonNegative] = Field(6.0, description="drilling pressure on the body")

    @field_validator("gravity", mode="before")
    @classmethod
    def _named(cls, v):
        return _gravity(v)


# --------------------------------------------------------------------------- solver settings


class ImpedanceSettings(Strict):
    n_points: Annotated[int, Field(ge=11, le=10_000_000)] = 2001
    refine_points: Annotated[int, Field(ge=0, le=100_000)] = 801
    mode_points: Annotated[int, Field(ge=2, le=10_000)] = 40


class ImpactInitial(Strict):
    """Initial state (paper Table 2 names): stem top x0, block y0 (null: on the stem), speeds.
    Positions relative to the horn tip's rest position, z up (towards the transducer)."""

    t0: Time = 0.0
    x0: Length = Field(-0.001, description="stem top below the horn's rest position: negative")
    xdot0: Velocity = 0.0
    y0: Length | None = None
    ydot0: Velocity = Field(0.5, description="block launch speed (paper section 5: 0.5 m/s)")


class ImpactSettings(Strict):
    """The free mass between horn and stem (docs/model.md section 2)."""

    mode: Literal["paper", "rock"] = "rock"
    u0: Annotated[Length, NonNegative] | None = Field(
        None, description="horn tip amplitude; null: the transducer's at the drive voltage")
    f: Annotated[Frequency, Positive] | None = Field(
        None, description="horn frequency; null: the drive frequency or computed resonance")
    mass_ratio: Annotated[Number, Positive] | None = Field(
        None, description="M/m; null: stem mass from the stem config")
    spring_accel: Acceleration | None = Field(
        None, description="F/M (paper Table 1: 10); null: stem.spring_force")
    body_free: bool = Field(True, description="rock mode: transducer body pressed by the "
                            "preload and free to follow the rock (false: body fixed)")
    body_weight_carried: bool = Field(True, description="the arm carries the body's weight: "
                                      "the preload is the whole drilling pressure")
    duration: Annotated[Time, Positive] = 0.05
    max_events: Annotated[int, Field(ge=1)] = 1_000_000
    max_wall_s: Annotated[Time, Positive] = 60.0
    zeno_time: Annotated[Time, Positive] = 1e-7
    sample_dt: Annotated[Time, NonNegative] | None = Field(
        None, description="trajectory sample spacing; null: 1/(16 f); 0: events only")
    sample_window: Annotated[Time, Positive] = Field(
        0.05, description="trajectories are sampled over the first sample_window of the run")
    kernel: Literal["auto", "aot", "numba", "python"] = Field(
        "auto", description="the free-mass solver's path: aot compiled ahead of time (built "
        "once, no numba at run time), numba its JIT, python uncompiled, auto the first that "
        "can run; all agree event by event")
    horn: Literal["prescribed", "oscillator"] = Field(
        "prescribed", description="prescribed: the tip vibrates as u0 cos(2 pi f t) whatever "
        "the impacts; oscillator: the tip is the transducer's working mode (BVD modal mass, "
        "stiffness, damping at calibration.loaded_q), driven at the drive voltage and kicked "
        "by every impact (docs/model.md 5.5); u0 is then unused")
    initial: ImpactInitial = ImpactInitial()
    foot_radiation: bool = Field(True, description="stem.model elastic: the stem's foot "
                                 "radiates waves into the rock while it touches (Lysmer's "
                                 "dashpot, docs/model.md (M68))")
    contact_stiffness: Annotated[Stiffness, Positive, Field(le=1e11)] | None = Field(
        None, description="stem.model elastic: a linear contact stiffness between block and "
        "stem top (docs/model.md (M64)), at most 1e11 N/m (stiffer contacts cost pieces of "
        "picoseconds; use direct contact); null: direct contact (M63)")
    stem_solver: Literal["exact", "lattice"] | None = Field(
        None, description="stem.model elastic: exact (the rod solver, d'Alembert's waves "
        "as Chebyshev pieces, docs/model.md 5.7.3) or lattice (the same ends on a "
        "characteristic lattice of stem_cells cells, second order, docs/model.md 5.7.4); "
        "null: exact in udrill impact, lattice in udrill drill")
    stem_cells: Annotated[int, Field(ge=4, le=4096)] | None = Field(
        None, description="stem_solver lattice: cells along the stem (time step = transit "
        "time / stem_cells); null: the fewest giving a step of at most 2.5 us, and at least "
        "8 (the prototype's 100 mm stem: 8; a 160 mm one: 13). On the prototype a blow's "
        "peak force and depth to about 3e-3 and the drill rates those of 64 cells within "
        "their errors; 32 for finer force histories, docs/model.md 5.7.4")
    stem_quiet: Annotated[Number, Field(ge=0, le=1e-3)] = Field(
        1e-6, description="stem_solver lattice: a stem resting on the rock whose waves are "
        "all within stem_quiet of the force scale of static is set static and skipped until "
        "the block comes back (the energy removed is booked); 0: never")


LOADED_Q = 422.0
"""Default of ``calibration.loaded_q``, FITTED (no published loaded Q of this drill was found):
:func:`ultradrill_cli.drilling.fit_loaded_q` on the prototype (embedded config, granite,
``simulation.drill.horn=coupled``, 138 V read as peak) gives Q = 422 for the paper's 22 um
(to 0.2 % in Q), and predicts 21 W against the measured 15 W.  Read as RMS (195 V peak) the
same fit gives 256 and 29.6 W.  The free transducer's Q is
5246: drilling loses 12 times more in the mode than the free stack and horn."""


@lru_cache(maxsize=1)
def stored_calibration() -> dict:
    """The constants written by ``udrill drill --rock all --calibrate --save-calibration
    ultradrill_cli/data/calibration.yaml`` (the packaged defaults of ``calibration:``)."""
    try:
        return (packaged.yaml_data("calibration.yaml") or {}).get("calibration", {})
    except FileNotFoundError:
        return {}


class LeaveOneOut(Strict):
    """The two constants fitted without one rock."""

    threshold_factor: Annotated[Number, NonNegative]
    crushing_factor: Annotated[Number, Positive]


class Calibration(Strict):
    """The rock law's two constants, FITTED to the paper's measured rates by
    ``udrill drill --rock all --calibrate`` (docs/calibration.md); their defaults are the
    stored fit (ultradrill_cli/data/calibration.yaml, that command's output)."""

    crushing_factor: Annotated[Number, Positive] = Field(
        default_factory=lambda: stored_calibration().get("crushing_factor", 3e4),
        description="the crushing branch: k_crush = crushing_factor * stem radius * "
        "compressive strength, in series with the elastic punch (fitted)")
    loaded_q: Annotated[Number, Positive] | None = Field(
        default_factory=lambda: stored_calibration().get("loaded_q", LOADED_Q),
        description="mechanical Q of the working mode while drilling: the losses of the "
        "loaded transducer (mounting, the body's contact with the rock) as one modal damping "
        "c_h = m_h w_s / loaded_q of the oscillator horn; FITTED to the paper's 22 um at "
        "138 V (peak) by drilling.fit_loaded_q; null: the free transducer's Q")
    threshold_factor: Annotated[Number, NonNegative] = Field(
        default_factory=lambda: stored_calibration().get("threshold_factor", 6.0),
        description="the rock crushes above threshold_factor x the ring-crack force (fitted)")
    leave_one_out: dict[str, LeaveOneOut] = Field(
        default_factory=lambda: stored_calibration().get("leave_one_out", {}),
        description="per rock: the two constants fitted on the other rocks (written by "
        "--calibrate)")
    data_key: str | None = Field(
        default_factory=lambda: stored_calibration().get("data_key"),
        description="digest of the data the constants were fitted to (written by --calibrate)")


class ContactSettings(Strict):
    """The stem on the rock (docs/model.md section 3): one blow and a few repeated blows."""

    pressure_index: Annotated[Number, Field(gt=-1)] = Field(
        -0.5, description="n of eq. 17: -0.5 flat punch, 0.5 Hertz")
    block_velocity: Annotated[Velocity, Positive] = Field(
        0.5, description="block speed hitting the resting stem (paper section 5: 0.5 m/s)")
    velocity: Annotated[Velocity, Positive] | None = Field(
        None, description="stem speed at the blow; null: from block_velocity by eq. 14")
    energy: Annotated[quantity("energy"), Positive] | None = Field(
        None, description="stem kinetic energy at the blow (overrides the speeds)")
    blows: Annotated[int, Field(ge=1, le=10_000)] = 3
    blow_interval: Annotated[Time, Positive] = Field(
        4e-3 / 3, description="time between blows (paper Fig. 11: 3 collisions in 4 ms)")
    memory: bool = Field(True, description="the rock remembers its loading (Lundberg's "
                         "reloading along k2); false: each blow meets fresh rock")
    # 81 x 61: fine enough that the stress map resolves the edge of the stem (41 x 31 showed
    # cells a third of a millimetre wide there), still about a second per run
    grid: tuple[Annotated[int, Field(ge=2, le=400)], Annotated[int, Field(ge=2, le=400)]] = (
        81, 61)
    extent: Annotated[Number, Positive] = Field(3.0, description="stress grid: 0..extent*a")
    elastic_stem: bool = Field(True, description="also solve the blow on the elastic stem "
                               "(d'Alembert waves, docs/model.md 5.7.1), beside the rigid one")
    foot_radiation: bool = Field(False, description="the elastic stem's foot radiates waves "
                                 "into the rock: Lysmer's dashpot 3.4 a^2 sqrt(G rho)/(1 - nu) "
                                 "beside the rock law while it touches (docs/model.md (M68)); "
                                 "the rigid blow has none")


ROCK_RECORD = ("name", "measured_rate_mm_min", "drillability", "sources", "ranges", "rules")


def _check_rock_edit(item: str) -> str:
    """One ``ROCK.FIELD=VALUE`` of ``simulation.drill.rock_edits``: a library rock, a property
    of it (not the paper's record of it), and a value the rock accepts."""
    name, dot, assignment = item.partition(".")
    field_name, eq, text = assignment.partition("=")
    field_name = field_name.strip()
    lib = rock_library()
    if not dot or not eq or name not in lib:
        raise ValueError(f"ROCK.FIELD=VALUE with ROCK one of {', '.join(sorted(lib))}")
    if field_name in ROCK_RECORD:
        raise ValueError(f"{field_name} is the paper's record of the rock, not a property to "
                         "vary; expected a property (density, youngs_modulus, poisson_ratio, "
                         "compressive_strength, tensile_strength)")
    try:
        Rock.model_validate(_resolve_named({"base": name, field_name: _yaml_value(text)},
                                           lib, "rock", _rock_key))
    except ValidationError as exc:
        path, given, expected = validation_rows(exc)[0]
        raise ValueError(f"{name}: rock.{path}: given {given}; expected {expected}") from None
    return item


class DrillSettings(Strict):
    """The whole chain, volts to mm/min (docs/model.md section 4)."""

    horn: Literal["coupled", "config"] = Field(
        "coupled", description="coupled: the horn tip is the transducer's working mode as an "
        "oscillator at the drive voltage, kicked by the impacts (simulation.impact.horn = "
        "oscillator); config: the prescribed amplitude simulation.impact.u0")
    duration: Annotated[Time, Positive] = Field(
        16.0, description="simulated time over which blows are counted, after the warm-up")
    warmup: Annotated[Time, NonNegative] = Field(
        2.0, description="simulated time first, not counted: the start-up transient of the "
        "free mass and the body (rates are stationary after about 2 s)")
    rocks: Literal["all"] | list[str] | None = Field(
        None, description="null: the config's rock; 'all': every library rock (the paper's "
        "six first), as the library has them, beside their measured rates; a list: those "
        "library rocks (udrill drill --rock all)")
    calibrate: bool = Field(
        False, description="fit threshold_factor and crushing_factor of calibration: to "
        "the measured rates of the rocks run (needs rocks; udrill drill --calibrate)")
    rock_edits: list[Annotated[str, AfterValidator(_check_rock_edit)]] = Field(
        [], description="ROCK.FIELD=VALUE: one field of one library rock changed for this "
        "run, to see how the rates and the fit depend on it (needs rocks; udrill drill "
        "--rock-set)")
    band_samples: Annotated[int, Field(ge=0, le=100_000)] = Field(
        32, description="samples of each rock's property ranges (rock.ranges) for its "
        "prediction band p05-p95; 0: no bands (udrill drill --band-samples)")
    band_seed: int = Field(
        0, description="seed of the band samples: the same seed draws the same rocks "
        "(udrill drill --band-seed)")
    fit_beta_step: Annotated[Number, Field(gt=0, le=9)] = Field(
        0.5, description="calibrate: the step of the fit's scan of threshold_factor over "
        "0..9 (a coarser step fits faster, less finely)")

    @field_validator("rocks", mode="before")
    @classmethod
    def _library_rocks(cls, v):
        lib = rock_library()
        if isinstance(v, str) and v != "all" or isinstance(v, list) and not v:
            raise ValueError(f"'all', null or a non-empty list of library rocks "
                             f"({', '.join(sorted(lib))})")
        if isinstance(v, list):
            unknown = [r for r in v if not isinstance(r, str) or _rock_key(r) not in lib]
            if unknown:
                raise ValueError(f"'all' or a list of library rocks ({', '.join(sorted(lib))})"
                                 f"; {unknown[0]!r} is not one")
            keys = [_rock_key(r) for r in v]
            if len(set(keys)) != len(keys):
                raise ValueError("a list of library rocks, each once")
            return keys
        return v

    @field_validator("calibrate", "rock_edits")
    @classmethod
    def _need_rocks(cls, v, info: ValidationInfo):
        if "rocks" not in info.data:  # rocks itself is invalid: reported there
            return v
        rocks = info.data["rocks"]
        if v and rocks is None:
            raise ValueError(f"simulation.drill.rocks set to 'all' or a list of library rocks "
                             f"(on the command line: --rock all) for {info.field_name}; rocks "
                             "is null, which runs only the config's rock (to edit that one: "
                             "--set rock.FIELD=VALUE)")
        if info.field_name == "rock_edits":
            names = sorted(rock_library()) if rocks == "all" else rocks or []
            seen = set()
            for item in v:
                name, _, assignment = item.partition(".")
                field_name = assignment.partition("=")[0].strip()
                if name not in names:
                    raise ValueError(f"ROCK.FIELD=VALUE with ROCK one of the rocks run "
                                     f"({', '.join(names)}); {item!r} is not")
                if (name, field_name) in seen:
                    raise ValueError(f"each rock field once; {name}.{field_name} is given "
                                     "twice")
                seen.add((name, field_name))
        return v


class Simulation(Strict):
    impedance: ImpedanceSettings = ImpedanceSettings()
    impact: ImpactSettings = ImpactSettings()
    contact: ContactSettings = ContactSettings()
    drill: DrillSettings = DrillSettings()


class DrillConfig(Strict):
    """A whole drill: transducer, drive, free mass, stem, rock, environment, settings."""

    name: str = "drill"
    description: str = ""
    transducer: Transducer
    drive: Drive = Drive()
    free_mass: FreeMass = FreeMass()
    stem: Stem = Stem()
    rock: Rock = "granite"  # type: ignore[assignment]
    environment: Environment = Environment()
    calibration: Calibration = Calibration()
    simulation: Simulation = Simulation()
    requirements: list[str] = []

    @field_validator("rock", mode="before")
    @classmethod
    def _lookup_rock(cls, v):
        return _resolve_named(v, rock_library(), "rock", _rock_key)


# --------------------------------------------------------------------------- loading

EMBEDDED = "prototype"


def embedded_text() -> str:
    return packaged.text("prototype.yaml")


def embedded_raw() -> dict:
    """The raw mapping of the embedded default (a fresh copy: callers change it)."""
    return copy.deepcopy(packaged.yaml_data("prototype.yaml"))


def _dotted(loc: tuple) -> str:
    out = ""
    for part in loc:
        if isinstance(part, int):
            out += f"[{part}]"
        else:
            out += ("." if out else "") + str(part)
    return out or "(top level)"


_REPR = reprlib.Repr()
_REPR.maxstring, _REPR.maxother, _REPR.maxlevel = 60, 60, 3
_REPR.maxlist = _REPR.maxtuple = _REPR.maxdict = _REPR.maxset = 6


def _given(value: Any) -> str:
    """What was given, cut to 60 characters. The value is cut while it is formatted
    (``reprlib``), never formatted whole first: a huge value costs nothing here."""
    text = _REPR.repr(value)
    return text if len(text) <= 60 else text[:57] + "..."


#: bounds of a YAML text (a config file or a --set value): its size, and the number of nodes
#: it expands to with its aliases followed (a "billion laughs" of nested aliases is refused)
MAX_YAML_BYTES = 1 << 20
MAX_YAML_NODES = 100_000


def _expanded_nodes(root: yaml.Node) -> int:
    """How many nodes the document has once every alias is expanded, counted without
    expanding anything (each distinct node once, with the size of what it holds)."""
    sizes: dict[int, int] = {}
    order, stack = [], [root]
    while stack:  # depth-first, iterative: a deep document cannot exhaust the stack
        node = stack.pop()
        if id(node) in sizes:
            continue
        sizes[id(node)] = -1
        order.append(node)
        if isinstance(node, yaml.SequenceNode):
            stack.extend(node.value)
        elif isinstance(node, yaml.MappingNode):
            stack.extend(x for pair in node.value for x in pair)
    for node in reversed(order):  # children before their parents
        if isinstance(node, yaml.SequenceNode):
            kids = node.value
        elif isinstance(node, yaml.MappingNode):
            kids = [x for pair in node.value for x in pair]
        else:
            kids = []
        sizes[id(node)] = min(1 + sum(max(sizes[id(k)], 1) for k in kids), 1 << 62)
    return sizes[id(root)]


def safe_yaml(text: str, source: str = "YAML") -> Any:
    """``yaml.safe_load`` with bounds: at most ``MAX_YAML_BYTES`` of text and
    ``MAX_YAML_NODES`` nodes with aliases expanded; beyond them ``ConfigError``.
    ``yaml.YAMLError`` for text that is not YAML, as ``yaml.safe_load``."""
    if len(text) > MAX_YAML_BYTES:
        raise ConfigError([(source, f"{len(text)} characters of YAML",
                            f"at most {MAX_YAML_BYTES} (1 MiB)")], "cannot read config")
    loader = yaml.SafeLoader(text)
    try:
        node = loader.get_single_node()
        if node is None:
            return None
        n = _expanded_nodes(node)
        if n > MAX_YAML_NODES:
            raise ConfigError([(source, f"YAML that expands to {n} nodes (aliases followed)",
                                f"at most {MAX_YAML_NODES}")], "cannot read config")
        return loader.construct_document(node)
    finally:
        loader.dispose()


def _clean_loc(loc: tuple) -> tuple:
    # drop pydantic's internal tags (function-after[...], union member names, ...)
    return tuple(
        p for p in loc if isinstance(p, int) or not ("[" in str(p) or str(p).startswith("function"))
    )


def validation_rows(err: ValidationError) -> list[tuple[str, str, str]]:
    rows = []
    seen = set()
    for e in err.errors(include_url=False):
        loc = _clean_loc(e["loc"])
        path = _dotted(loc)
        if e["type"] == "extra_forbidden":
            expected = "no such field (typo?)"
        elif e["type"] == "missing":
            expected = "a value (required field)"
        else:
            expected = e["msg"].removeprefix("Value error, ").removeprefix("expected ")
        key = (path, expected)
        if key in seen:
            continue
        seen.add(key)
        given = "nothing" if e["type"] == "missing" else _given(e.get("input"))
        rows.append((path, given, expected))
    return rows


def parse_yaml(text: str, source: str) -> dict:
    try:
        data = safe_yaml(text, source)
    except yaml.YAMLError as exc:
        mark = getattr(exc, "problem_mark", None)
        where = f"line {mark.line + 1}, column {mark.column + 1}" if mark else "?"
        problem = getattr(exc, "problem", None) or str(exc).splitlines()[0]
        raise ConfigError([(source, f"malformed YAML at {where}", f"valid YAML ({problem})")],
                          "cannot read config") from None
    if data is None:
        data = {}
    if not isinstance(data, dict):
        # the type only: this may be any file (extends: /etc/passwd), never echo its text
        raise ConfigError([(source, f"a YAML {type(data).__name__}, not a mapping",
                            "a YAML mapping of config sections")], "cannot read config")
    return data


def deep_merge(base: dict, over: dict) -> dict:
    """``over`` on top of ``base``: mappings merge key by key, anything else is replaced."""
    out = copy.deepcopy(base)
    for key, value in over.items():
        if isinstance(value, dict) and isinstance(out.get(key), dict) and "base" not in value:
            out[key] = deep_merge(out[key], value)
        else:
            out[key] = copy.deepcopy(value)
    return out


def _extends(raw: dict, here: Path | None, chain: tuple = ()) -> dict:
    """Resolve ``extends: NAME|PATH``: the named config (``prototype`` is the embedded
    default; a path is relative to the extending file) with this file's keys merged on top."""
    if "extends" not in raw:
        return raw
    target = raw.pop("extends")
    if not isinstance(target, str):
        raise ConfigError([("extends", _given(target), "the name or path of a config")],
                          "cannot read config")
    if target in chain:
        raise ConfigError([("extends", _given(target), "no cycle of extends")],
                          "cannot read config")
    if target == EMBEDDED:
        parent, parent_here = embedded_raw(), None
    else:
        p = Path(target) if here is None or Path(target).is_absolute() else here / target
        parent, _ = read_raw(p, chain + (target,))
        parent_here = p.parent
        strange = [k for k in parent if k != "extends" and k not in DrillConfig.model_fields]
        if strange:
            # a file that is not a config: name it, count its keys, never echo its content
            raise ConfigError([("extends", f"{target!r}, a mapping with {len(strange)} "
                                f"key(s) that are not config sections",
                                "a udrill config (sections such as drive, transducer)")],
                              "cannot read config")
    parent = _extends(parent, parent_here, chain + (target,))
    return deep_merge(parent, raw)


def read_raw(path: str | Path | None, chain: tuple = ()) -> tuple[dict, str]:
    """The raw mapping of a config file (or of the embedded default) and its name.

    ``extends:`` is resolved, so the mapping is complete.
    """
    if path is None:
        return embedded_raw(), EMBEDDED
    p = Path(path)
    if not p.exists():
        raise ConfigError([(str(p), "a path that does not exist", "an existing YAML file")],
                          "cannot read config")
    if p.is_dir():
        raise ConfigError([(str(p), "a directory", "a YAML file")], "cannot read config")
    try:
        text = p.read_text()
    except (OSError, UnicodeDecodeError) as exc:
        raise ConfigError([(str(p), type(exc).__name__, "a readable UTF-8 YAML file")],
                          "cannot read config") from None
    return _extends(parse_yaml(text, str(p)), p.parent, chain), p.stem


def _split_path(path: str) -> list[str | int]:
    parts: list[str | int] = []
    for chunk in path.replace("[", ".").replace("]", "").split("."):
        if chunk == "":
            raise ValueError("empty path segment")
        parts.append(int(chunk) if chunk.lstrip("-").isdigit() else chunk)
    return parts


def _exists(tree: Any, parts: list) -> bool:
    node = tree
    for p in parts:
        if isinstance(p, int):
            if not isinstance(node, list) or not -len(node) <= p < len(node):
                return False
            node = node[p]
        else:
            if not isinstance(node, dict) or p not in node:
                return False
            node = node[p]
    return True


def apply_set(raw: dict, resolved: dict, assignment: str) -> None:
    """Apply one ``dotted.path=value`` override to ``raw`` in place (value parsed as YAML)."""
    if "=" not in assignment:
        raise ConfigError([("--set", _given(assignment), "dotted.path=value")], "bad --set")
    path, _, text = assignment.partition("=")
    set_path(raw, resolved, path.strip(), _yaml_value(text), "--set " + _given(assignment))


def _yaml_value(text: str) -> Any:
    """The value of an override, read as YAML (a plain string when it is not YAML), within
    the bounds of ``safe_yaml``."""
    try:
        return safe_yaml(text, "--set value")
    except yaml.YAMLError:
        return text


def set_path(raw: dict, resolved: dict, path: str, value: Any, given: str | None = None) -> None:
    """Set ``path`` (``a.b[2].c``) to ``value`` in ``raw`` in place.

    The path must name a field of the resolved config (defaults and library entries
    included) or one already present in ``raw``. A library name met on the way (a material
    given as ``steel_45``) becomes ``{base: steel_45}`` so that one of its fields can be set.
    """
    given = given or _given(value)
    try:
        parts = _split_path(path)
    except ValueError:
        raise ConfigError([(path or "--set", given, "dotted.path=value")], "bad --set") from None
    if not (_exists(resolved, parts) or _exists(raw, parts)):
        raise ConfigError([(path, given, "a field of the config")], "unknown --set path")
    node: Any = raw
    for i, p in enumerate(parts[:-1]):
        nxt = parts[i + 1]
        child = node[p] if isinstance(node, list) else node.get(p)
        if child is None or (isinstance(child, str) and not isinstance(nxt, int)):
            # a section left to its default, or a library name being overridden field by field
            child = {"base": child} if isinstance(child, str) else {}
            node[p] = child
        node = child
    node[parts[-1]] = value


def validate(raw: dict) -> DrillConfig:
    try:
        return DrillConfig.model_validate(raw)
    except ValidationError as err:
        raise ConfigError(validation_rows(err)) from None


def load_raw(path: str | Path | None = None,
             sets: list[str] | None = None) -> tuple[dict, DrillConfig, str]:
    """The one place where ``--set`` overrides are applied: (raw mapping with the overrides,
    validated config, config name). The raw mapping is what sweeps and tune vary further.

    Raises ``ConfigError`` for anything the user must fix.
    """
    raw, name = read_raw(path)
    cfg = validate(copy.deepcopy(raw))
    if sets:
        resolved = cfg.model_dump(mode="python")
        for assignment in sets:
            apply_set(raw, resolved, assignment)
        cfg = validate(copy.deepcopy(raw))
    return raw, cfg, name


def load_config(path: str | Path | None = None,
                sets: list[str] | None = None) -> tuple[DrillConfig, str]:
    """Load, override and validate a config.

    Parameters
    ----------
    path : str or Path or None
        A YAML config file; None for the embedded default (the paper's prototype,
        ``configs/prototype.yaml``).
    sets : list of str, optional
        ``dotted.path=value`` overrides, as ``--set`` on the command line (values read as
        YAML, units allowed: ``"drive.voltage=100 V"``).

    Returns
    -------
    config : DrillConfig
        The validated config, every quantity in SI units.
    name : str
        The config's name (its ``name`` field or file stem), used in result file names.

    Raises
    ------
    ConfigError
        For anything the user must fix; its ``rows`` are (dotted path, given, expected).
    """
    _, cfg, name = load_raw(path, sets)
    return cfg, name


def rock_edit_configs(cfg: DrillConfig) -> dict[str, DrillConfig]:
    """Library rock -> the config to run it with, for each rock that
    ``simulation.drill.rock_edits`` changes (the config's other fields as they are)."""
    edits: dict[str, list[str]] = {}
    for item in cfg.simulation.drill.rock_edits:
        name, _, assignment = item.partition(".")
        edits.setdefault(name, []).append(f"rock.{assignment}")
    out = {}
    for name, assignments in edits.items():
        raw = cfg.model_dump(mode="json")
        raw["rock"] = name
        resolved = validate(copy.deepcopy(raw)).model_dump(mode="python")
        for assignment in assignments:
            apply_set(raw, resolved, assignment)
        out[name] = validate(raw)
    return out


def to_yaml(cfg: DrillConfig) -> str:
    """The fully resolved config (materials and rock expanded) as YAML."""
    data = cfg.model_dump(mode="json")
    return yaml.safe_dump(data, sort_keys=False, allow_unicode=True)


def field_kind(path: str) -> str | None:
    """The physical kind (``units.KINDS``) of a config field by its dotted path
    (``drive.voltage`` -> ``voltage``), from its pydantic annotation; None for a pure number,
    a name or an unknown path."""
    model, kind = DrillConfig, None
    for part in _split_path(path):
        if isinstance(part, int):
            continue
        fields = getattr(model, "model_fields", None)
        if not fields or part not in fields:
            return None
        info = fields[part]
        kind = _kind_of(info.annotation, info.metadata)
        model = _submodel(info.annotation)
    return kind


def field_unit(path: str) -> str:
    """SI unit of a config field (``drive.voltage`` -> ``V``); "" when it has none."""
    kind = field_kind(path)
    return KINDS[kind][0] if kind else ""


def _kind_of(annotation, metadata) -> str | None:
    # units.quantity(kind) binds the kind as a default argument of its validator
    for m in list(metadata) + [a for t in _walk(annotation) for a in typing.get_args(t)[1:]]:
        fn = getattr(m, "func", None)
        for d in getattr(fn, "__defaults__", None) or ():
            if isinstance(d, str) and d in KINDS:
                return d
    return None


def _walk(t):
    yield t
    for a in typing.get_args(t):
        if not isinstance(a, (str, int, float)) and a is not type(None):
            yield from _walk(a)


def _submodel(annotation):
    for t in _walk(annotation):
        if isinstance(t, type) and hasattr(t, "model_fields"):
            return t
    return None
