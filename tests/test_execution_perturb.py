"""Perturbation syntax (unit tests; the end-to-end runs are in test_execution.py)."""

from __future__ import annotations

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from tampbt.errors import UsageError
from tampbt.execution.perturb import KINDS, Perturbation


@pytest.mark.parametrize(("text", "expected"), [
    ("nudge", Perturbation("nudge", None, 2.0)),
    ("nudge@3.5", Perturbation("nudge", None, 3.5)),
    ("relocate:drink_juice@8", Perturbation("relocate", "drink_juice", 8.0)),
    ("relocate:cube_red=shelf_left_top@1", Perturbation("relocate", "cube_red=shelf_left_top", 1.0)),
    ("drop#20", Perturbation("drop", None, 0.0, 20)),
    ("REMOVE:drink_cola", Perturbation("remove", "drink_cola", 2.0)),
])
def test_parse(text: str, expected: Perturbation) -> None:
    assert Perturbation.parse(text) == expected


@pytest.mark.parametrize(("text", "needle"), [
    ("explode@1", "unknown perturbation 'explode'"),
    ("nudge@soon", "bad time 'soon'"),
    ("nudge@-1", "must be >= 0"),
    ("nudge#x", "bad tick 'x'"),
    ("nudge#-3", "must be >= 0"),
])
def test_bad_perturbations(text: str, needle: str) -> None:
    with pytest.raises(UsageError, match=needle):
        Perturbation.parse(text)


@settings(derandomize=True, max_examples=50, deadline=None)
@given(st.sampled_from(KINDS), st.one_of(st.none(), st.from_regex(r"[a-z_]{1,10}", fullmatch=True)),
       st.one_of(st.integers(0, 500).map(lambda t: ("#", t)),
                 st.floats(0, 300, allow_nan=False).map(lambda t: ("@", round(t, 3)))))
def test_round_trip(kind, target, when) -> None:
    mark, value = when
    text = kind + (f":{target}" if target else "") + f"{mark}{value}"
    parsed = Perturbation.parse(text)
    assert Perturbation.parse(str(parsed)) == parsed
