"""Template files of the generated trees: where they come from and how they are expanded.

A template is a BehaviorTree.CPP format 4 XML file. Two kinds of placeholder:

* ``${name}`` anywhere in an attribute value is replaced by a value of the step (``tree_id``,
  ``step``, ``object``, ``pose``...; see docs/generate.md). ``$$`` is a literal ``$``. The
  value is inserted as text, so it needs no XML escaping in the template.
* An element ``<Motions/>`` (Action Level templates) or ``<PlanSteps/>`` (the Execute
  ActionPlan template) is replaced by the generated nodes: the step's motions, the plan's
  indexed SubTrees.

Built-in templates live in this package's ``templates/`` folder; a user folder overrides any
of them by file name and may add templates for new action kinds (``<kind>.xml``).
"""

from __future__ import annotations

import re
import string
import xml.etree.ElementTree as ET
from collections.abc import Mapping, Sequence
from importlib import resources
from pathlib import Path

from tampbt.bt import Document, read_text
from tampbt.bt.xml_reader import parse_bt_xml
from tampbt.errors import InputError


def _kind_templates() -> dict[str, str]:
    from tampbt.tamp.kinds import KINDS  # each kind module names its template

    return {name: kind.template for name, kind in KINDS.items()}


#: Template file of each built-in action kind; other kinds use ``<kind>.xml``, and a
#: user-defined kind of tamp.xml without one falls back to ``generic.xml``.
KIND_TEMPLATES: Mapping[str, str] = _kind_templates()
TASK_LEVEL_TEMPLATE = "task_level.xml"
EXECUTE_PLAN_TEMPLATE = "execute_plan.xml"
GENERIC_TEMPLATE = "generic.xml"
#: Element placeholders and what replaces them.
ELEMENT_PLACEHOLDERS: Mapping[str, str] = {"Motions": "the step's motion nodes",
                                           "PlanSteps": "one SubTree per plan step"}

_KIND_RE = re.compile(r"^[A-Za-z][A-Za-z0-9_]*$")


def template_name_for_kind(kind: str) -> str | None:
    """The template file name of an action kind, or None if ``kind`` is not a valid name."""
    if kind in KIND_TEMPLATES:
        return KIND_TEMPLATES[kind]
    return f"{kind}.xml" if _KIND_RE.match(kind) else None


def step_template(templates: TemplateSet, kind: str, fallback: str | None) -> str | None:
    """The template a step of ``kind`` uses: the kind's own (``<kind>.xml`` for others)
    when it exists, else ``fallback`` (a user-defined kind's, usually ``generic.xml``)."""
    name = template_name_for_kind(kind)
    if name is not None and templates.has(name):
        return name
    if fallback is not None and templates.has(fallback):
        return fallback
    return None


class TemplateSet:
    """The built-in templates, overridden file by file by ``user_dir`` when given."""

    def __init__(self, user_dir: str | Path | None = None) -> None:
        self.user_dir = Path(user_dir) if user_dir is not None else None
        if self.user_dir is not None and not self.user_dir.is_dir():
            raise InputError(f"templates folder {self.user_dir} does not exist or is not a "
                             "folder")
        self._builtin = resources.files("tampbt.generate.templates")

    def _user_file(self, name: str) -> Path | None:
        if self.user_dir is None:
            return None
        path = self.user_dir / name
        return path if path.is_file() else None

    def has(self, name: str) -> bool:
        """Whether a template of this file name exists (user folder or built-in)."""
        return self._user_file(name) is not None or self._builtin.joinpath(name).is_file()

    def is_user(self, name: str) -> bool:
        """Whether the user folder overrides (or adds) this template."""
        return self._user_file(name) is not None

    def source(self, name: str) -> str:
        """Where the template comes from (for error messages)."""
        user = self._user_file(name)
        return str(user) if user is not None else f"<built-in template {name}>"

    def available(self) -> list[str]:
        """File names of every template that can be used."""
        names = {p.name for p in self._builtin.iterdir() if p.name.endswith(".xml")}
        if self.user_dir is not None:
            names |= {p.name for p in self.user_dir.glob("*.xml")}
        return sorted(names)

    def text(self, name: str) -> str:
        """The template's XML text."""
        user = self._user_file(name)
        try:
            if user is not None:
                return user.read_text(encoding="utf-8")
            return self._builtin.joinpath(name).read_text(encoding="utf-8")
        except (OSError, UnicodeDecodeError) as error:
            raise InputError(f"cannot read template: {error}", file=self.source(name)) from None

    def expand(self, name: str, values: Mapping[str, str], known: Sequence[str],
               elements: Mapping[str, Sequence[ET.Element]] | None = None, *,
               what: str = "") -> Document:
        """Parse template ``name`` with its placeholders replaced; returns its trees.

        ``values`` are the ``${...}`` values available here; ``known`` every placeholder name
        that exists at all (a known one without a value means this step has none, e.g. a
        pick without a nominal pose). ``elements`` replace element placeholders; each given
        one must be used. ``what`` names the step in messages.
        """
        source = self.source(name)
        root = parse_bt_xml(self.text(name), file=source)
        if root.tag != "root":
            raise InputError("a template must have a <root> element", file=source)
        elements = dict(elements or {})
        used: set[str] = set()
        for parent in list(root.iter()):
            for key, value in list(parent.attrib.items()):
                parent.set(key, _substitute(value, values, known, source, parent, what))
            children = list(parent)
            if not any(c.tag in ELEMENT_PLACEHOLDERS for c in children):
                continue
            for child in children:
                if child.tag not in ELEMENT_PLACEHOLDERS:
                    continue
                if child.tag not in elements:
                    raise InputError(f"<{child.tag}/> cannot be used in this template",
                                     file=source, line=getattr(child, "sourceline", None),
                                     hint="element placeholders: <Motions/> in Action Level "
                                          "templates, <PlanSteps/> in execute_plan.xml")
                used.add(child.tag)
                index = list(parent).index(child)
                parent.remove(child)
                for offset, new in enumerate(elements[child.tag]):
                    clone = _clone(parent, new)
                    clone.tail = child.tail
                    parent.insert(index + offset, clone)
        if root.find("include") is not None:
            raise InputError("templates cannot <include> other files", file=source)
        missing = sorted(set(elements) - used)
        if missing:
            raise InputError(f"the template has no <{missing[0]}/> element, so "
                             f"{ELEMENT_PLACEHOLDERS[missing[0]]} would be lost", file=source)
        return read_text(ET.tostring(root, encoding="unicode"), file=source)


def _clone(like: ET.Element, element: ET.Element) -> ET.Element:
    """A deep copy of ``element`` made with ``like``'s element class (the parser's)."""
    clone = like.makeelement(element.tag, dict(element.attrib))
    clone.text = element.text
    for child in element:
        sub = _clone(like, child)
        sub.tail = child.tail
        clone.append(sub)
    return clone


def _substitute(value: str, values: Mapping[str, str], known: Sequence[str], source: str,
                element: ET.Element, what: str) -> str:
    if "$" not in value:
        return value
    line = getattr(element, "sourceline", None)
    try:
        return string.Template(value).substitute(values)
    except KeyError as error:
        key = str(error.args[0])
        if key in known:
            raise InputError(f"{what or 'this step'} has no value for ${{{key}}}", file=source,
                             line=line, hint="the template needs it; check the TAMP solution "
                                             "(or pass the PDDL task for preconditions/"
                                             "effects/arg_*)") from None
        raise InputError(f"unknown placeholder ${{{key}}}", file=source, line=line,
                         hint="available: " + ", ".join(f"${{{k}}}" for k in sorted(values))
                         ) from None
    except ValueError:
        raise InputError(f"bad placeholder in {value!r}", file=source, line=line,
                         hint="write ${name}, or $$ for a literal $") from None
