"""The sweep's parameter aliases: a short name for a dotted config path, and the solver a
parameter needs by default.  Imports nothing, so that the commands' help can list them
without loading the sweep (``udrill --help`` stays fast)."""

#: alias -> (dotted config path, default solver)
ALIASES: dict[str, tuple[str, str]] = {
    "u0": ("simulation.impact.u0", "impact"),
    "f": ("simulation.impact.f", "impact"),
    "voltage": ("drive.voltage", "impedance"),
    "block_mass": ("free_mass.mass", "impact"),
    "mass_ratio": ("simulation.impact.mass_ratio", "impact"),
    "alpha1": ("free_mass.alpha1", "impact"),
    "alpha2": ("free_mass.alpha2", "impact"),
    "spring_force": ("stem.spring_force", "impact"),
    "preload": ("environment.preload", "impact"),
    "gravity": ("environment.gravity", "impact"),
    "rock": ("rock", "drill"),
    "stem_diameter": ("stem.diameter", "impact"),
    "stem_length": ("stem.length", "contact"),
    "block_velocity": ("simulation.contact.block_velocity", "contact"),
    "pressure_index": ("simulation.contact.pressure_index", "contact"),
    "horn_length": ("transducer.horn[-1].length", "impedance"),
    "rings": ("transducer.stack.rings", "impedance"),
}
