"""Every Kautham problem file of a Kautham checkout through ``tampbt snapshot``: which load
as a scene and, for the others, the one-line refusal (docs/kautham.md, "The public demos").

The corpus is not in this repository. Fetch it first, e.g.

    git clone --depth 1 https://github.com/iocroblab/kautham /tmp/kautham
    python tools/kautham_corpus.py /tmp/kautham            # or its demos/ folder
    python tools/kautham_corpus.py /tmp/kautham --only chess --pictures out/corpus

Each XML file under the folder whose root element is ``<Problem>`` is snapshotted in a
process of its own (``tampbt snapshot FILE -o PNG``; ``--timeout`` seconds each). A run
counts as *loaded* when it exits 0 with the picture written, *refused* when it exits 2
with one ``error:`` line and no traceback, and *crashed* otherwise (a traceback, a signal,
a time-out: a defect of tampbt). The table (markdown) and the JSON go to ``--output``
(default bench/results/kautham-corpus.{md,json}); the exit code is 1 when anything crashed.
"""

from __future__ import annotations

import argparse
import json
import os
import re
import subprocess
import sys
import time
from collections import Counter
from concurrent.futures import ThreadPoolExecutor
from dataclasses import asdict, dataclass
from pathlib import Path

import defusedxml.ElementTree as SafeET

RESULTS = Path(__file__).resolve().parent.parent / "bench" / "results"


@dataclass(frozen=True)
class Entry:
    """One problem file's outcome."""

    problem: str  # relative to the corpus folder
    robots: tuple[str, ...]  # the <Robot robot=> models
    formats: tuple[str, ...]  # mesh file extensions the robots' and obstacles' URDFs use
    outcome: str  # loaded | refused | crashed
    message: str  # the error line (refused, crashed) or the warnings count (loaded)
    seconds: float


def problem_files(root: Path) -> list[Path]:
    """Every ``*.xml`` under ``root`` whose root element is ``<Problem>``, sorted."""
    found = []
    for path in sorted(root.rglob("*.xml")):
        try:
            tag = SafeET.parse(path).getroot().tag
        except Exception:  # malformed files are not problems: skip them
            continue
        if tag == "Problem":
            found.append(path)
    return found


def _models_root(problem: Path) -> Path | None:
    for parent in problem.parents:
        if (parent / "models").is_dir():
            return parent / "models"
    return None


def describe(problem: Path) -> tuple[tuple[str, ...], tuple[str, ...]]:
    """The problem's robot models and the mesh formats of all its bodies' URDFs (read
    directly, as a user would look, so that a refused problem is still described)."""
    root = SafeET.parse(problem).getroot()
    robots = tuple(r.get("robot", "?") for r in root.iter("Robot"))
    models = [r.get("robot") for r in root.iter("Robot")] + [
        o.get("obstacle") for o in root.iter("Obstacle")]
    formats: set[str] = set()
    base = _models_root(problem)
    for model in models:
        if not model:
            continue
        for candidate in (problem.parent / model, *(base / model,) * (base is not None)):
            if candidate.is_file():
                text = candidate.read_text(errors="replace")
                for name in re.findall(r'filename\s*=\s*"([^"]+)"', text):
                    formats.add(Path(name).suffix.lower().lstrip(".") or "?")
                break
        else:
            formats.add("missing")
    return robots, tuple(sorted(formats))


def snapshot(problem: Path, picture: Path, timeout: float) -> tuple[str, str, float]:
    """Run ``tampbt snapshot`` on ``problem``: (outcome, message, seconds)."""
    picture.parent.mkdir(parents=True, exist_ok=True)
    picture.unlink(missing_ok=True)
    start = time.perf_counter()
    try:
        done = subprocess.run(
            [sys.executable, "-m", "tampbt", "snapshot", str(problem), "-o", str(picture)],
            capture_output=True, text=True, timeout=timeout,
            env={**os.environ, "PYTHONHASHSEED": "0"})
    except subprocess.TimeoutExpired:
        return "crashed", f"no answer in {timeout:.0f} s", time.perf_counter() - start
    seconds = time.perf_counter() - start
    err = done.stderr.strip().splitlines()
    if "Traceback" in done.stderr:
        return "crashed", next((x for x in reversed(err) if x.strip()), "traceback"), seconds
    if done.returncode == 0 and picture.is_file():
        warnings = [x for x in err if x.startswith("warning")]
        return "loaded", f"{len(warnings)} warning(s)" if warnings else "", seconds
    errors = [x for x in err if x.startswith("error:")]
    if done.returncode == 2 and len(errors) == 1:
        return "refused", errors[0].removeprefix("error: "), seconds
    return "crashed", f"exit {done.returncode}: {err[-1] if err else 'no message'}", seconds


def _reason(message: str, root: Path) -> str:
    """The refusal without the corpus's absolute paths (the table reads the same anywhere)."""
    return message.replace(str(root) + os.sep, "").replace("|", "\\|")


def table(entries: list[Entry], root: Path) -> str:
    """The markdown table: a summary line, then one row per problem."""
    counts = Counter(e.outcome for e in entries)
    lines = [f"{len(entries)} problem files: {counts['loaded']} loaded, "
             f"{counts['refused']} refused, {counts['crashed']} crashed", "",
             "| problem | robots | model formats | outcome | why not / notes |",
             "|---|---|---|---|---|"]
    for e in entries:
        robots = ", ".join(Path(r).name for r in e.robots) or "none"
        lines.append(f"| {e.problem} | {robots} | {' '.join(e.formats) or '-'} | {e.outcome} "
                     f"| {_reason(e.message, root)} |")
    return "\n".join(lines) + "\n"


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0], epilog=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("corpus", type=Path, help="a Kautham checkout or its demos/ folder")
    parser.add_argument("--only", default="", help="only problems whose path contains this")
    parser.add_argument("--timeout", type=float, default=300.0, help="seconds per problem")
    parser.add_argument("--jobs", type=int, default=2, help="problems snapshotted at once")
    parser.add_argument("--pictures", type=Path, default=None,
                        help="keep the snapshots in this folder (default: a scratch folder)")
    parser.add_argument("--output", type=Path, default=RESULTS / "kautham-corpus",
                        help="writes OUTPUT.md and OUTPUT.json")
    args = parser.parse_args()
    root = args.corpus.resolve()
    if (root / "demos").is_dir():
        root = root / "demos"
    if not root.is_dir():
        parser.error(f"{args.corpus}: not a folder (pass a Kautham checkout or its demos/)")
    problems = [p for p in problem_files(root) if args.only in str(p.relative_to(root))]
    if not problems:
        parser.error(f"{root}: no Kautham problem files (root element <Problem>) found")
    import tempfile

    with tempfile.TemporaryDirectory(prefix="tampbt-corpus-") as scratch:
        pictures = args.pictures or Path(scratch)

        def one(problem: Path) -> Entry:
            rel = str(problem.relative_to(root))
            robots, formats = describe(problem)
            outcome, message, seconds = snapshot(
                problem, pictures / (rel.replace(os.sep, "__") + ".png"), args.timeout)
            print(f"{outcome:8} {seconds:5.1f} s  {rel}" + (f": {message}" if message else ""),
                  flush=True)
            return Entry(rel, robots, formats, outcome, message, round(seconds, 2))

        with ThreadPoolExecutor(max(1, args.jobs)) as pool:
            entries = list(pool.map(one, problems))
    text = table(entries, root)
    print()
    print(text)
    args.output.parent.mkdir(parents=True, exist_ok=True)
    args.output.with_suffix(".md").write_text(text)
    args.output.with_suffix(".json").write_text(json.dumps(
        {"corpus": str(root), "entries": [asdict(e) for e in entries]}, indent=2) + "\n")
    print(f"wrote {args.output.with_suffix('.md')} and .json")
    return 1 if any(e.outcome == "crashed" for e in entries) else 0


if __name__ == "__main__":
    raise SystemExit(main())
