"""``tamp.xml`` of a tampconfig's import, and the copies of its PDDL: the objects and regions
the PDDL names, a geometric test per predicate, an action kind per schema, and the ktmpb
entries' controls as explicit configurations (``<configurations>``)."""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from pathlib import Path
from xml.sax.saxutils import quoteattr

from tampbt.kautham.import_state import Configured, Importer, Placed
from tampbt.kautham.writing import values
from tampbt.task.problem import PlanningTask


def write_tamp_xml(imp: Importer, out: Path, task: PlanningTask, placed: Sequence[Placed],
                   region_names: Mapping[str, tuple[str, str | None]]) -> None:
    """Write ``out/domain.pddl``, ``out/problem.pddl`` and ``out/tamp.xml``
    (``region_names``: PDDL location -> scene region, base region or None)."""
    cfg, report = imp.loaded.config, imp.report
    robot_pddl = imp.robot_pddl(task)
    (out / "domain.pddl").write_text(task.domain_text, encoding="utf-8")
    (out / "problem.pddl").write_text(task.problem_text, encoding="utf-8")
    t = ['<?xml version="1.0"?>',
         f"<!-- Imported by tampbt import-kautham from {cfg.file.name}: the ktmpb entries' "
         "controls as explicit configurations (docs/kautham.md). -->",
         f"<tamp name={quoteattr(cfg.file.stem)} seed=\"0\" max_task_replans=\"3\">",
         '  <files domain="domain.pddl" problem="problem.pddl" scene="scene.xml"/>',
         "  <objects>",
         f"    <robot pddl={quoteattr(robot_pddl)} scene={quoteattr(imp.loaded.robot_name)}/>"]
    for p in placed:
        if p.pddl is not None:
            t.append(f"    <object pddl={quoteattr(p.pddl)} scene={quoteattr(p.name)}/>")
    for location, (scene_region, base_region) in region_names.items():
        base_attr = f" base={quoteattr(base_region)}" if base_region else ""
        t.append(f"    <region pddl={quoteattr(location)} scene={quoteattr(scene_region)}"
                 f"{base_attr}/>")
    t += ["  </objects>", "  <predicates>"]
    for predicate, test in predicate_tests(task).items():
        if test is None:
            report.drop(f"predicate {predicate!r}: no geometric test (bookkeeping)")
            continue
        t.append(f"    <predicate name={quoteattr(predicate)} test=\"{test}\"/>")
        report.map(f"predicate {predicate!r} -> {test}")
    t.append("  </predicates>")
    t += _kinds_lines(imp)
    t.append("  <actions>")
    for name in task.action_names:
        if name in imp.custom_kinds:
            custom_roles, variables, _ = imp.custom_kinds[name]
            attrs_text = " ".join(f"{r}=\"{v}\"" for r, v in zip(custom_roles, variables,
                                                                  strict=True))
            t.append(f"    <{name} name={quoteattr(name)} {attrs_text}/>")
            continue
        roles = action_roles(name, task.action_parameters(name))
        if roles is None:
            report.drop(f"action {name!r}: not a pick, place or move")
            continue
        kind, mapping = roles
        attrs_text = " ".join(f"{role}=\"{var}\"" for role, var in mapping)
        t.append(f"    <{kind} name={quoteattr(name)} {attrs_text}/>")
    ik_entries = [e for e in cfg.actions if e.kind in ("Pick", "Place") and not e.grasps]
    only = " ".join(imp.custom_kinds) or "false" if ik_entries else "true"
    if ik_entries:
        report.drop(f"<configurations only=\"true\">: {len(ik_entries)} Pick/Place entr"
                    f"{'y is' if len(ik_entries) == 1 else 'ies are'} planned by IK, so task "
                    f"planning may use every grounding (only=\"{only}\")")
    t += ["  </actions>", f'  <configurations only="{only}">']
    seen: set[str] = set()
    for item in imp.configured:
        if item.action in seen:
            continue
        seen.add(item.action)
        parts = _configured_attributes(item)
        t.append(f"    <!-- {cfg.file.name} {item.source} -->")
        t.append(f"    <configured {' '.join(parts)}/>")
        report.map(f"{item.action}: configured from {cfg.file.name} {item.source}")
    t += ["  </configurations>", "</tamp>"]
    (out / "tamp.xml").write_text("\n".join(t) + "\n", encoding="utf-8")


def _configured_attributes(item: Configured) -> list[str]:
    """The attributes of one ``<configured>`` element."""
    parts = [f"action={quoteattr(item.action)}"]
    if item.base is not None:
        parts.append(f"base=\"{values(item.base)}\"")
    for key, numbers in (("pre", item.pre), ("configuration", item.configuration),
                         ("after", item.after)):
        if numbers is not None:
            parts.append(f"{key}=\"{values(numbers)}\"")
    if item.planned_for is not None:
        pose = (*item.planned_for.position, *item.planned_for.quaternion)
        parts.append(f"planned_for=\"{values(pose)}\"")
    return parts


def _kinds_lines(imp: Importer) -> list[str]:
    """The ``<kinds>`` of ktmpb's own actions: kinds whose groundings are all configured
    (their primitive is never planned: ``only="..."`` forbids the unconfigured ones)."""
    if not imp.custom_kinds:
        return []
    file = imp.loaded.config.file.name
    t = ["  <kinds>"]
    for name, (roles, _, line) in imp.custom_kinds.items():
        t.append(f"    <!-- {file} line {line}: ktmpb's own action; its configured "
                 "groundings below -->")
        t.append(f"    <kind name={quoteattr(name)} roles={quoteattr(' '.join(roles))}>")
        t.append('      <joints values="home"/>' if imp.loaded.robot.joints
                 else '      <wait seconds="0.1"/>')
        t.append("    </kind>")
    return [*t, "  </kinds>"]


def predicate_tests(task: PlanningTask) -> dict[str, str | None]:
    """Each PDDL predicate's geometric test, from the types its initial facts (or its name)
    give; None = bookkeeping."""
    out: dict[str, str | None] = {}
    by_types = {("robot", "location"): "robot-at-region",
                ("obstacle", "location"): "object-in-region",
                ("robot", "obstacle"): "holding", ("robot",): "hand-empty"}
    by_name = {"at": "robot-at-region", "in": "object-in-region", "holding": "holding"}
    for predicate, arg_types in task.predicates.items():
        facts = [a for a in task.init if a.predicate == predicate]
        types = tuple(task.objects.get(x, "?") for x in facts[0].args) if facts else None
        test = by_types.get(types) if types else None
        if test is None and predicate in by_name and len(arg_types) == 2:
            test = by_name[predicate]
        out[predicate] = test
    return out


def action_roles(name: str, params: Sequence[tuple[str, str]]) -> tuple[
        str, list[tuple[str, str]]] | None:
    """The action kind and its roles from the schema's parameter types."""
    kind = name.lower()
    if kind not in ("pick", "place", "move"):
        return None
    mapping: list[tuple[str, str]] = []
    locations = [v for v, t in params if t == "location"]
    for var, type_name in params:
        if type_name == "robot":
            mapping.append(("robot", var))
        elif type_name == "obstacle" and kind != "move":
            mapping.append(("object", var))
        elif type_name == "location":
            if kind == "move":
                mapping.append(("from" if var == locations[0] else "to", var))
            else:
                mapping.append(("region", var))
    return kind, mapping
