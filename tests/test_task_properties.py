"""Property tests (hypothesis) for the PDDL reader and the problem writer."""

from __future__ import annotations

from pathlib import Path

from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from tampbt.errors import InputError
from tampbt.task import Atom, State, load_task, problem_text
from tampbt.task.examples import PICK_PLACE_DOMAIN, pick_and_place
from tampbt.task.sexpr import SList, Symbol, parse, to_nested, to_text

SETTINGS = settings(derandomize=True, max_examples=60, deadline=None,
                    suppress_health_check=[HealthCheck.function_scoped_fixture])

names = st.from_regex(r"[a-z][a-z0-9_-]{0,8}", fullmatch=True)


@st.composite
def sexprs(draw, depth: int = 0):
    if depth > 3 or draw(st.booleans()):
        text = draw(names)
        return Symbol(text, text, 0, 0)
    return SList([draw(sexprs(depth + 1)) for _ in range(draw(st.integers(0, 4)))], 0, 0)


@SETTINGS
@given(sexprs())
def test_sexpr_text_round_trip(expr) -> None:
    root = expr if isinstance(expr, SList) else SList([expr])
    again = parse(to_text(root), "x.pddl")
    assert to_nested(again) == to_nested(root)


@SETTINGS
@given(st.text(alphabet="() ab?-;\n\t:", max_size=60))
def test_any_text_either_parses_or_is_a_located_input_error(text: str) -> None:
    try:
        parse(text, "x.pddl")
    except InputError as error:
        assert error.file == "x.pddl" and error.line is not None


@SETTINGS
@given(st.data())
def test_written_problem_parses_again_with_the_same_state(tmp_path_factory, data) -> None:
    folder = tmp_path_factory.mktemp("w")
    n = data.draw(st.integers(1, 6))
    domain, problem = folder / "d.pddl", folder / "p.pddl"
    domain.write_text(PICK_PLACE_DOMAIN)
    problem.write_text(pick_and_place(n)[1])
    task = load_task(domain, problem)
    objects = [f"o{i}" for i in range(1, n + 1)]
    regions = ["r1", "r2", "r3"]
    held = data.draw(st.sampled_from([None, *objects]))
    atoms = {Atom("robot-at", ("rob", data.draw(st.sampled_from(regions))))}
    atoms |= {Atom("in", (o, data.draw(st.sampled_from(regions)))) for o in objects if o != held}
    atoms.add(Atom("holding", ("rob", held)) if held else Atom("hand-empty", ("rob",)))
    state = State(frozenset(atoms))
    rewritten = folder / "rewritten.pddl"
    rewritten.write_text(problem_text(task, state, comment="perceived state"))
    again = load_task(domain, rewritten)
    assert again.init == state
    assert again.objects == task.objects and again.goal_text == task.goal_text
    assert again.warnings == ()


def test_written_problem_is_readable(tmp_path: Path) -> None:
    domain, problem = tmp_path / "d.pddl", tmp_path / "p.pddl"
    domain.write_text(PICK_PLACE_DOMAIN)
    problem.write_text(pick_and_place(2)[1])
    task = load_task(domain, problem)
    text = problem_text(task, task.init)
    assert "    o1 o2 - movable" in text and "    (in o1 r1)" in text
    assert text.count("\n") > 10  # one atom per line, diffable
