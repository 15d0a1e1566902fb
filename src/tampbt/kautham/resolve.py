"""Finding the files a Kautham problem or a ktmpb configuration names, and reading them.

Kautham and ktmpb name files relative to the file naming them, to the demo's folder
(``<directory name="/demos/OMPL_geo_demos/Table_Rooms_R2/"/>``) below a Kautham root, and
models relative to the demos' ``models/`` folder. The published demos are split over
repositories (a ktmpb configuration under one root, the problem it names under another), so
every reference is looked up in order: beside the referring file, in the ``models/`` folder
of any folder above it, then in each ``--search`` folder (directly, below the demo
directory, and in its ``models/`` folder). A reference found nowhere is one error naming the
missing file, the referring file and line, and where it was looked for.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path

from tampbt.errors import InputError, read_text_file
from tampbt.xmlfile import XmlNode, parse_xml


@dataclass(frozen=True)
class Resolver:
    """Where referenced files are looked for: the ``--search`` folders and the demo
    directory (``<directory name=...>``, relative to a Kautham root)."""

    search: tuple[Path, ...] = ()
    directory: str = ""
    # Paths resolved so far (name, referrer) -> path: the report lists them.
    found: dict[tuple[str, str], Path] = field(default_factory=dict, compare=False)

    def with_directory(self, directory: str) -> Resolver:
        """The same search folders with the demo directory ``directory``."""
        return Resolver(self.search, directory, self.found)

    def candidates(self, name: str, referrer: Path, *, models: bool = False) -> list[Path]:
        """Every path ``name`` may be at, in the order they are tried."""
        ref = Path(name.strip())
        if ref.is_absolute():
            return [ref]
        out = [referrer.parent / ref]
        if models:
            here = referrer.parent
            out += [folder / "models" / ref for folder in (here, *here.parents)]
        demo = self.directory.strip().strip("/")
        for folder in self.search:
            out.append(folder / ref)
            if demo:
                out.append(folder / demo / ref)
            if models:
                out.append(folder / "models" / ref)
                if demo:
                    # Kautham roots keep the models beside the demos: demos/models/.
                    out.append(folder / Path(demo).parts[0] / "models" / ref)
        seen: list[Path] = []
        for path in out:
            if path not in seen:
                seen.append(path)
        return seen

    def resolve(self, name: str, referrer: Path, line: int | None, what: str, *,
                models: bool = False) -> Path:
        """The path of the file ``name`` that ``referrer`` (at ``line``) names, or an
        :class:`InputError` naming the missing file, the referrer and where it looked."""
        if not name.strip():
            raise InputError(f"empty {what} name", file=referrer, line=line,
                             hint=f"name the {what} file")
        tried = self.candidates(name, referrer, models=models)
        for path in tried:
            if path.is_file():
                self.found[(name.strip(), str(referrer))] = path
                return path
        where = ", ".join(str(p.parent) for p in tried[:4])
        more = f" and {len(tried) - 4} more" if len(tried) > 4 else ""
        raise InputError(
            f"{what} {name.strip()!r} not found (looked in {where}{more})",
            file=referrer, line=line,
            hint="pass the folder that holds it with --search DIR (e.g. the Kautham root "
                 "with demos/)")


def read_xml(path: Path, what: str, root: str | Sequence[str]) -> XmlNode:
    """Parse the XML file ``path`` (a ``what``) and check its root element is ``root``."""
    text = read_text_file(path, what)
    if not text.strip():
        raise InputError(f"empty {what}", file=path, line=1,
                         hint=f"the file is empty or truncated: restore the {what}")
    node = parse_xml(text, str(path))
    roots = (root,) if isinstance(root, str) else tuple(root)
    if node.tag not in roots:
        expected = " or ".join(f"<{r}>" for r in roots)
        raise InputError(f"root element must be {expected} for a {what}, got <{node.tag}>",
                         file=path, line=node.line, hint=f"pass a {what}")
    return node


def text_floats(node: XmlNode, file: Path, what: str, count: int | None = None) -> tuple[
        float, ...]:
    """The numbers in ``node``'s text (spaces or commas between them), finite."""
    raw = node.text.replace(",", " ").split()
    try:
        values = tuple(float(v) for v in raw)
    except ValueError:
        raise InputError(f"<{node.tag}> ({what}) must hold numbers, got {node.text.strip()!r}",
                         file=file, line=node.line, hint="write numbers separated by spaces"
                         ) from None
    if any(v != v or v in (float("inf"), float("-inf")) for v in values):
        raise InputError(f"<{node.tag}> ({what}) must hold finite numbers", file=file,
                         line=node.line)
    if count is not None and len(values) != count:
        raise InputError(f"<{node.tag}> ({what}) needs {count} numbers, got {len(values)}",
                         file=file, line=node.line)
    return values


def attr_float(node: XmlNode, name: str, file: Path, default: float | None = None) -> float:
    """Attribute ``name`` of ``node`` as a finite number (``default`` when absent)."""
    raw = node.attrib.get(name)
    if raw is None:
        if default is None:
            raise InputError(f"<{node.tag}> needs attribute {name!r}", file=file,
                             line=node.line)
        return default
    try:
        value = float(raw)
    except ValueError:
        raise InputError(f"attribute {name!r} of <{node.tag}> must be a number, got {raw!r}",
                         file=file, line=node.line) from None
    if value != value or value in (float("inf"), float("-inf")):
        raise InputError(f"attribute {name!r} of <{node.tag}> must be finite", file=file,
                         line=node.line)
    return value
