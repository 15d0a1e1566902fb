"""The import report: what was mapped, what was dropped, the data defects of the originals."""

from __future__ import annotations

import json
from dataclasses import dataclass, field
from pathlib import Path

from tampbt.kautham.tampconfig import Defect


@dataclass
class ImportReport:
    """Collected while importing; written as ``import-report.md`` and ``.json``."""

    tampconfig: Path
    problem: Path
    units: float = 1.0
    mapped: list[str] = field(default_factory=list)
    dropped: list[str] = field(default_factory=list)
    defects: list[Defect] = field(default_factory=list)
    warnings: list[str] = field(default_factory=list)
    models: list[tuple[str, str]] = field(default_factory=list)
    files: dict[str, str] = field(default_factory=dict)

    def map(self, text: str) -> None:
        """Something carried over."""
        self.mapped.append(text)

    def drop(self, text: str) -> None:
        """Something of the originals the import does not carry over."""
        if text not in self.dropped:
            self.dropped.append(text)

    def defect(self, defect: Defect) -> None:
        """A data defect of the original files (reported, not fixed)."""
        if defect not in self.defects:
            self.defects.append(defect)

    def warn(self, text: str) -> None:
        """A model conversion warning."""
        self.warnings.append(text)

    def as_json(self) -> dict[str, object]:
        """The report as JSON-ready data."""
        return {
            "tampconfig": str(self.tampconfig), "problem": str(self.problem),
            "metres_per_unit": self.units, "files": self.files,
            "models": [{"source": s, "converted": c} for s, c in self.models],
            "mapped": self.mapped, "dropped": self.dropped,
            "defects": [{"file": str(d.file), "line": d.line, "message": d.message}
                        for d in self.defects],
            "warnings": self.warnings,
        }

    def markdown(self) -> str:
        """The report as Markdown."""
        out = [f"# Import of {self.tampconfig.name}", "",
               f"- ktmpb configuration: `{self.tampconfig}`",
               f"- Kautham problem: `{self.problem}`"]
        out += [f"- {what}: `{path}`" for what, path in self.files.items()]
        if self.units != 1.0:
            out.append(f"- units: the Kautham files are in units of {self.units:g} m "
                       "(centimetres); every length was scaled to metres")
        else:
            out.append("- units: metres, as in the Kautham files")
        sections = (("Models converted", [f"`{s}` -> `{c}`" for s, c in self.models]),
                    ("Mapped", self.mapped), ("Dropped (no counterpart, not used)",
                                              self.dropped),
                    ("Data defects of the original files (reported, not fixed)",
                     [str(d) for d in self.defects]),
                    ("Model warnings", self.warnings))
        for title, items in sections:
            out += ["", f"## {title}", ""]
            out += [f"- {item}" for item in items] or ["- none"]
        return "\n".join(out) + "\n"

    def write(self, out: Path, final: Path) -> None:
        """Write both forms into ``out`` (the folder that becomes ``final``)."""
        (out / "import-report.md").write_text(self.markdown(), encoding="utf-8")
        (out / "import-report.json").write_text(json.dumps(self.as_json(), indent=2) + "\n",
                                                encoding="utf-8")
