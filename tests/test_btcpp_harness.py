"""The BehaviorTree.CPP check harness (tools/btcpp_check) declares exactly the catalogue.

The harness loads generated trees in the real C++ library (it needs a BehaviorTree.CPP
checkout, so it is run by hand: tools/btcpp_check/check.sh); this test keeps its node
registrations in step with ``tampbt.generate.nodes.CATALOGUE``.
"""

from __future__ import annotations

import re
from pathlib import Path

from tampbt.generate import CATALOGUE

HARNESS = Path(__file__).resolve().parents[1] / "tools" / "btcpp_check" / "harness.cpp"
CPP_TYPES = {int: "int", float: "double", str: "std::string", bool: "bool"}


def _registrations() -> dict[str, tuple[str, set[tuple[str, str, str]]]]:
    text = HARNESS.read_text()
    out = {}
    for kind, node_id, body in re.findall(r'\b(cond|act)\("(\w+)", \{(.*?)\}\);', text, re.S):
        ports = {(name, "input" if direction == "Input" else "output", cpp_type)
                 for direction, cpp_type, name in
                 re.findall(r'(Input|Output)Port<([\w:]+)>\("(\w+)"', body)}
        out[node_id] = ("Condition" if kind == "cond" else "Action", ports)
    return out


def test_harness_registers_every_catalogue_node_with_its_ports() -> None:
    registered = _registrations()
    assert set(registered) == {spec.id for spec in CATALOGUE}
    for spec in CATALOGUE:
        kind, ports = registered[spec.id]
        assert kind == spec.kind.value, spec.id
        expected = {(p.name, p.direction, CPP_TYPES.get(p.type, str(p.type))) for p in spec.ports}
        assert ports == expected, spec.id
