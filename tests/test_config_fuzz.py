"""Property test: any random edit of the prototype config ends in a result or in exit code 2.

Never an unhandled exception, and never an output file after a refused config.
"""

from __future__ import annotations

import copy
import tempfile
from pathlib import Path

import yaml
from conftest import udrill
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from ultradrill_cli.config import embedded_text

BASE = yaml.safe_load(embedded_text())


def _paths(node, prefix=()):
    out = []
    if isinstance(node, dict):
        for k, v in node.items():
            out.append(prefix + (k,))
            out.extend(_paths(v, prefix + (k,)))
    elif isinstance(node, list):
        for i, v in enumerate(node):
            out.append(prefix + (i,))
            out.extend(_paths(v, prefix + (i,)))
    return out


PATHS = _paths(BASE)
RETYPES = [None, True, "abc", "22 kg", "22 um", [], {}, [1, 2], {"base": "nothing"}, 3, -1,
           0, "nan", "inf", 1e308, "1e-400", "16.147 kHz", "pzt4", "granite", "series"]
SCALES = [-1.0, 0.0, 1e-9, 1e-3, 0.5, 2.0, 1e3, 1e9, 1e300]


def _parent(data, path):
    node = data
    for p in path[:-1]:
        node = node[p]
    return node


def _rescale(value, factor):
    if isinstance(value, bool):
        return value
    if isinstance(value, (int, float)):
        return value * factor
    if isinstance(value, str):
        head, _, unit = value.partition(" ")
        try:
            return f"{float(head) * factor} {unit}".strip()
        except ValueError:
            return value
    return value


edits = st.lists(
    st.tuples(st.sampled_from(range(len(PATHS))), st.sampled_from(["drop", "rename", "retype",
                                                                    "rescale"]),
              st.sampled_from(RETYPES), st.sampled_from(SCALES)),
    min_size=1, max_size=3,
)


def apply(data, edit):
    idx, op, new, factor = edit
    path = PATHS[idx]
    try:
        parent = _parent(data, path)
        key = path[-1]
        value = parent[key]
    except (KeyError, IndexError, TypeError):
        return  # an earlier edit removed it
    if not isinstance(parent, (dict, list)):
        return  # an earlier edit replaced its parent by a scalar ("abc"[2] is not a place)
    if op == "drop":
        del parent[key]
    elif op == "rename" and isinstance(parent, dict):
        parent[str(key) + "x"] = parent.pop(key)
    elif op == "retype":
        parent[key] = copy.deepcopy(new)
    else:
        parent[key] = _rescale(value, factor)


@settings(max_examples=150, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(edits)
def test_random_edits_end_in_result_or_exit_2(edit_list):
    data = copy.deepcopy(BASE)
    for e in edit_list:
        apply(data, e)
    with tempfile.TemporaryDirectory() as tmp:
        cfg = Path(tmp) / "edited.yaml"
        cfg.write_text(yaml.safe_dump(data))
        out = Path(tmp) / "out.h5"
        try:  # an exception escaping the command (a traceback for the user) fails the test
            r = udrill("impedance", cfg, "--points", "101", "--out", out)
        except Exception as exc:
            raise AssertionError((edit_list, repr(exc))) from exc
        assert r.returncode in (0, 1, 2), (edit_list, r.returncode)
        if r.returncode == 2:
            # no result file and no temporary file next to it
            assert list(Path(tmp).iterdir()) == [cfg], edit_list
