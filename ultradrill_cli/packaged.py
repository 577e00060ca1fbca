"""The package's own data files (``ultradrill_cli/data``): their text, and their YAML parsed
once per process.

These files ship with the package and are trusted, so their YAML is parsed by libyaml's C
parser when PyYAML was built with it (``yaml.CSafeLoader``: the embedded default, the material
and rock libraries and the paper's values parse in a few milliseconds instead of the forty the
pure-Python parser takes at every start); without libyaml, by the pure-Python ``SafeLoader``.
Both build the same mappings (tests/test_packaged.py checks every file).  A user's config is
not read here: ``config.safe_yaml`` reads it, with its bounds.
"""

from __future__ import annotations

from functools import cache
from importlib import resources
from typing import Any


def text(name: str) -> str:
    """The text of the data file ``name`` (a path below ``ultradrill_cli/data``)."""
    return resources.files("ultradrill_cli").joinpath("data", name).read_text("utf-8")


def names(folder: str) -> list[str]:
    """The YAML files of a folder of data (``"rocks"``), as ``folder/file.yaml``, sorted."""
    entries = resources.files("ultradrill_cli").joinpath("data", folder).iterdir()
    return sorted(f"{folder}/{e.name}" for e in entries if e.name.endswith(".yaml"))


def loader():
    """The YAML loader class for data files: ``yaml.CSafeLoader`` if there, else
    ``yaml.SafeLoader``."""
    import yaml

    return getattr(yaml, "CSafeLoader", yaml.SafeLoader)


@cache
def yaml_data(name: str) -> Any:
    """The parsed YAML of the data file ``name``, read once per process.

    The same object on every call: callers that change what they get must copy it first."""
    import yaml

    return yaml.load(text(name), Loader=loader())  # a safe loader: as yaml.safe_load
