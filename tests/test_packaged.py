"""The package's data files (:mod:`ultradrill_cli.packaged`): parsed by libyaml's C parser when
there, they give exactly what the pure-Python safe parser gives; the embedded default read
from them is the mapping that the bounded config reader (``config.parse_yaml``) gives."""

from importlib import resources

import pytest
import yaml

from ultradrill_cli import config, packaged

DATA = resources.files("ultradrill_cli").joinpath("data")
FILES = sorted([e.name for e in DATA.iterdir() if e.name.endswith(".yaml")]
               + packaged.names("rocks"))


def test_every_data_file_is_listed():
    assert {"prototype.yaml", "materials.yaml", "paper.yaml", "calibration.yaml",
            "rocks/granite.yaml"} <= set(FILES)


@pytest.mark.parametrize("name", FILES)
def test_a_data_file_parses_as_the_pure_python_safe_parser_parses_it(name):
    expected = yaml.load(packaged.text(name), Loader=yaml.SafeLoader)
    got = packaged.yaml_data(name)
    assert got == expected
    assert repr(got) == repr(expected)  # the same types too (1 and 1.0 are ==, not the same)


def test_the_c_parser_is_used_when_pyyaml_has_it():
    assert packaged.loader() is getattr(yaml, "CSafeLoader", yaml.SafeLoader)


def test_the_embedded_default_is_what_the_config_reader_reads():
    raw = config.embedded_raw()
    assert raw == config.parse_yaml(config.embedded_text(), "prototype.yaml (embedded)")
    raw["drive"] = "changed"  # a fresh copy each time: the parsed file stays as read
    assert config.embedded_raw() != raw
