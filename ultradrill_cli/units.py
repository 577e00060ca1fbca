"""Physical quantities in configs: SI numbers or strings with units, checked for dimension.

A config value for a length may be ``0.022``, ``"22 mm"``, ``"22e-3"`` (PyYAML reads
exponent numbers without a dot as strings) or ``"2.2 cm"``; it is stored as a float in SI.
The unit registry is built once, lazily, and never mutated (so configs pickle cleanly to
joblib and Dask workers: only floats end up in them).

Importing pint and building its registry takes longer than the rest of a small run, and the
embedded default alone holds dozens of unit strings. So every string pint has converted is
remembered on disk (``$UDRILL_CACHE_DIR``, else ``$XDG_CACHE_HOME/udrill``, else
``~/.cache/udrill``; one JSON file per pint version): a later process reads the float pint gave
(JSON keeps it exactly) and never imports pint for it. Only successful conversions are kept;
anything new or wrong goes through pint as before. ``UDRILL_CACHE_DIR=off`` turns it off.
"""

from __future__ import annotations

import atexit
import json
import math
import os
from functools import lru_cache
from pathlib import Path
from typing import Annotated, Any

from pydantic import BeforeValidator, PlainSerializer

#: SI unit of each physical kind used in configs, with a readable name for messages.
KINDS: dict[str, tuple[str, str]] = {
    "length": ("m", "a length"),
    "mass": ("kg", "a mass"),
    "time": ("s", "a time"),
    "frequency": ("Hz", "a frequency"),
    "force": ("N", "a force"),
    "voltage": ("V", "a voltage"),
    "pressure": ("Pa", "a pressure or modulus"),
    "density": ("kg/m^3", "a density"),
    "velocity": ("m/s", "a velocity"),
    "acceleration": ("m/s^2", "an acceleration"),
    "energy": ("J", "an energy"),
    "stiffness": ("N/m", "a stiffness"),
    "damping": ("N*s/m", "a mechanical resistance (N s/m)"),
    "compliance": ("m^2/N", "an elastic compliance"),
    "piezo_charge": ("m/V", "a piezoelectric charge constant (m/V = C/N)"),
}


@lru_cache(maxsize=1)
def registry():
    import pint

    return pint.UnitRegistry()


def to_si(value: Any, kind: str) -> float:
    """Return ``value`` as a float in the SI unit of ``kind``.

    Numbers are taken as SI already. Strings are parsed with pint: a bare number string
    (``"22e-6"``) is SI, a string with a unit is converted and must have the right dimension.
    Raises ``ValueError`` with a message saying what was expected.
    """
    unit, what = KINDS[kind]
    if isinstance(value, bool):
        raise ValueError(f"expected {what} in {unit} (number or string with units), got a boolean")
    if isinstance(value, (int, float)):
        return _finite(float(value), what, unit)
    if not isinstance(value, str):
        raise ValueError(
            f"expected {what} in {unit} (number or string with units), got {type(value).__name__}"
        )
    return _parse(value.strip(), kind)


def user_cache_dir() -> Path | None:
    """udrill's cache directory: ``$UDRILL_CACHE_DIR``, else ``$XDG_CACHE_HOME/udrill``, else
    ``~/.cache/udrill``; None with ``UDRILL_CACHE_DIR=off``."""
    where = os.environ.get("UDRILL_CACHE_DIR")
    if where == "off":
        return None
    if not where:
        where = os.path.join(os.environ.get("XDG_CACHE_HOME") or os.path.expanduser("~/.cache"),
                             "udrill")
    return Path(where)


def _cache_file() -> Path | None:
    where = user_cache_dir()
    if where is None:
        return None
    from importlib.metadata import PackageNotFoundError, version

    try:
        pint_version = version("pint")
    except PackageNotFoundError:
        return None
    return where / f"units-pint-{pint_version}.json"


class _DiskCache:
    """(text, kind) -> SI float as pint converted it, shared by processes through one file.

    Read once per process; new entries are merged into the file at exit (atomic replace: a
    reader sees the old file or the new one; a lost race only costs a conversion later)."""

    def __init__(self):
        self.path: Path | None = None
        self.known: dict[str, float] | None = None
        self.new: dict[str, float] = {}

    @staticmethod
    def key(text: str, kind: str) -> str:
        return f"{kind}|{text}"

    def _load(self) -> dict[str, float]:
        if self.known is None:
            self.known = {}
            self.path = _cache_file()
            if self.path is not None:
                try:
                    data = json.loads(self.path.read_text())
                    self.known = {k: float(v) for k, v in data.items()}
                except (OSError, ValueError, TypeError, AttributeError):
                    pass
        return self.known

    def get(self, text: str, kind: str) -> float | None:
        return self._load().get(self.key(text, kind))

    def put(self, text: str, kind: str, value: float) -> None:
        k = self.key(text, kind)
        self._load()[k] = value
        if not self.new:
            atexit.register(self.flush)
        self.new[k] = value

    def flush(self) -> None:
        if not self.new or self.path is None:
            return
        try:
            self.path.parent.mkdir(parents=True, exist_ok=True)
            try:
                merged = json.loads(self.path.read_text())
            except (OSError, ValueError):
                merged = {}
            if not isinstance(merged, dict):
                merged = {}
            merged.update(self.new)
            tmp = self.path.with_name(f"{self.path.name}.{os.getpid()}.tmp")
            tmp.write_text(json.dumps(merged, sort_keys=True))
            os.replace(tmp, self.path)
            self.new = {}
        except OSError:
            pass  # a read-only home: the cache is only a speed-up


_DISK = _DiskCache()


@lru_cache(maxsize=4096)
def _parse(text: str, kind: str) -> float:
    """A string quantity in SI (pure, so cached: sweeps validate thousands of configs)."""
    unit, what = KINDS[kind]
    try:
        return _finite(float(text), what, unit)
    except ValueError as exc:
        if "finite" in str(exc):
            raise
    cached = _DISK.get(text, kind)
    if cached is not None:
        return cached
    value = _pint_parse(text, kind)
    _DISK.put(text, kind, value)
    return value


def _pint_parse(text: str, kind: str) -> float:
    unit, what = KINDS[kind]
    import pint

    ureg = registry()
    try:
        q = ureg.Quantity(text)
    except Exception as exc:  # pint's parser raises many kinds (tokenize.TokenError for
        # "(138 V", KeyError, IndexError, ...): each means "not a quantity"
        raise ValueError(f"expected {what} like '1.5 {unit}', could not read {text!r}") from exc
    if not isinstance(q, ureg.Quantity):  # e.g. a bare expression that pint evaluates to a number
        return _finite(float(q), what, unit)
    try:
        return _finite(float(q.to(unit).magnitude), what, unit)
    except pint.errors.DimensionalityError:
        raise ValueError(
            f"expected {what} (unit {unit}), got {text!r} which is {q.dimensionality}"
        ) from None


def _finite(x: float, what: str, unit: str) -> float:
    if not math.isfinite(x):
        raise ValueError(f"expected {what} in {unit} as a finite number, got {x}")
    return x


def quantity(kind: str):
    """An annotated float type for pydantic fields of a physical ``kind`` (SI storage)."""
    return Annotated[
        float,
        BeforeValidator(lambda v, _k=kind: to_si(v, _k)),
        PlainSerializer(lambda v: float(v), return_type=float),
    ]


Length = quantity("length")
Mass = quantity("mass")
Time = quantity("time")
Frequency = quantity("frequency")
Force = quantity("force")
Voltage = quantity("voltage")
Pressure = quantity("pressure")
Density = quantity("density")
Velocity = quantity("velocity")
Acceleration = quantity("acceleration")
Stiffness = quantity("stiffness")
Damping = quantity("damping")
Compliance = quantity("compliance")
PiezoCharge = quantity("piezo_charge")


def dimensionless(value: Any) -> Any:
    """Numbers, or strings holding numbers (PyYAML's ``"1e3"``); anything else unchanged."""
    if isinstance(value, str):
        try:
            return float(value.strip())
        except ValueError:
            return value
    return value


Number = Annotated[float, BeforeValidator(dimensionless)]


#: the unit of a summary figure, from the suffix of its name (``resonance_hz`` -> Hz):
#: (suffix, pint unit, CF unit string for HDF5 ``units`` attributes); longest suffixes first
FIGURE_UNITS: tuple[tuple[str, str, str], ...] = tuple(sorted([
    ("_mm_min", "mm/min", "mm min-1"), ("_n_s_m", "N*s/m", "N s m-1"),
    ("_m_s_v", "m/s/V", "m s-1 V-1"), ("_m_v", "m/V", "m V-1"),
    ("_m_s", "m/s", "m s-1"), ("_n_s", "N*s", "N s"), ("_n_m", "N/m", "N m-1"),
    ("_hz", "Hz", "Hz"), ("_ohm", "ohm", "ohm"), ("_h", "H", "H"), ("_n_v", "N/V", "N V-1"),
    ("_pa", "Pa", "Pa"), ("_kg", "kg", "kg"),
    ("_w", "W", "W"), ("_v", "V", "V"), ("_f", "F", "F"), ("_j", "J", "J"), ("_n", "N", "N"),
    ("_j_m3", "J/m^3", "J m-3"), ("_1_s", "1/s", "s-1"), ("_s", "s", "s"), ("_m", "m", "m"),
], key=lambda row: -len(row[0])))

#: figures whose names end like a unit but are pure numbers
DIMENSIONLESS_FIGURES = frozenset({
    "q_m", "k_eff", "horn_gain", "mass_ratio", "alpha1", "alpha2", "force_balance_error",
    "status", "events", "stem_impacts", "horn_impacts", "zeno_accumulations", "log_error",
    "leave_one_out_log_error", "blows_above_threshold", "blows", "pressure_index_n",
    "threshold_factor", "crushing_factor", "loo_log_error", "loo_rms_log_error",
    "baseline_loo_rms_log_error", "energy_balance_error", "rock_energy_error",
    "fracture_check_error", "electrical_balance_error", "oscillator_error",
    "transducer_efficiency",
    "free_mass_efficiency",
    "removal_efficiency", "overall_efficiency", "collisions", "pinches", "stress_margin",
    "rock_contacts", "top_contacts", "elastic_to_rigid_peak_force",
    "elastic_stem_rock_contacts", "elastic_stem_top_contacts",
    "elastic_stem_energy_balance_error", "stem_loss_factor",
})


def has_unit(name: str) -> bool:
    """Whether a summary figure's unit is known: its name ends in a unit suffix of
    ``FIGURE_UNITS`` or it is listed as a pure number in ``DIMENSIONLESS_FIGURES``."""
    return name in DIMENSIONLESS_FIGURES or any(name.endswith(s) for s, _, _ in FIGURE_UNITS)


def figure_unit(name: str, style: str = "cf") -> str:
    """The unit of a summary figure by its name: CF style (``m s-1``, "1" for a pure number)
    or pint style (``m/s``, "" for a pure number)."""
    pure = "1" if style == "cf" else ""
    if name in DIMENSIONLESS_FIGURES:
        return pure
    if name == "seconds":           # a run's wall time (sweeps, tunes), by its whole name
        return "s"
    for suffix, pint_unit, cf_unit in FIGURE_UNITS:
        if name.endswith(suffix):
            return cf_unit if style == "cf" else pint_unit
    return pure
