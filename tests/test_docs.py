"""References to the design reference (docs/) and to BENCHMARKS.md resolve to real sections.

Code, tests, configs and the docs themselves cite sections as ``docs/<file>.md §<n>`` (or a
range ``§<a>–<b>``); inside a docs page a bare ``§<n>`` means a section of that page. Config
descriptions cite ``BENCHMARKS.md §D.<n>``. Each must name an existing file and a heading
numbered so. The old starting design is cited nowhere outside docs/ any more.
"""

from __future__ import annotations

import re
from collections.abc import Iterator
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
DOCS = ROOT / "docs"
SCANNED_DIRS = ("muse_graph", "factors", "tests", "configs", "data", "benchmarks", "experiments",
                "notebooks", "docs")  # fmt: skip
SCANNED_FILES = ("README.md", "BENCHMARKS.md", "Makefile", "pyproject.toml")
SUFFIXES = {".py", ".md", ".yaml", ".yml", ".toml", ".txt", ".cfg"}

NUM = r"\d+(?:\.\d+)*"
HEADING = re.compile(rf"^#{{1,6}}\s+({NUM})\.?\s", re.M)
DOC_REF = re.compile(rf"docs/([\w-]+\.md)(?:\s+§({NUM})(?:\s*[–-]\s*({NUM}))?)?")
LOCAL_REF = re.compile(rf"(?<!\.md )§({NUM})(?:\s*[–-]\s*({NUM}))?")
BENCH_HEADING = re.compile(r"^#{1,6}\s+(D\.\d+)\s", re.M)
BENCH_REF = re.compile(r"BENCHMARKS\.md ((?:§D\.\d+(?:, )?)+)")  # one or a list: §D.4, §D.5
OLD_NAME = "DE" + "SIGN"  # spelled apart so that this file does not match itself
# The lead sets this to True once apply-design-refs.py has replaced the old references (issue 14).
OLD_REFS_REPLACED = True


def _text_files() -> Iterator[Path]:
    for name in SCANNED_FILES:
        if (ROOT / name).is_file():
            yield ROOT / name
    for d in SCANNED_DIRS:
        for p in sorted((ROOT / d).rglob("*")):
            if p.is_file() and p.suffix in SUFFIXES and ".venv" not in p.parts:
                yield p


def _sections(path: Path) -> set[str]:
    return set(HEADING.findall(path.read_text(encoding="utf-8")))


def _rel(p: Path) -> str:
    return str(p.relative_to(ROOT))


def test_docs_headings_are_numbered_once() -> None:
    pages = sorted(DOCS.glob("*.md"))
    assert len(pages) >= 8, f"docs/ should hold the index and seven pages, found {pages}"
    for page in pages:
        nums = HEADING.findall(page.read_text(encoding="utf-8"))
        dup = sorted({n for n in nums if nums.count(n) > 1})
        assert not dup, f"{_rel(page)}: section numbers used twice: {dup}"
        if page.name != "README.md":
            assert "1" in nums, f"{_rel(page)}: has no section 1"


def test_every_docs_reference_names_an_existing_section() -> None:
    sections = {p.name: _sections(p) for p in DOCS.glob("*.md")}
    bad: list[str] = []
    n_refs = 0
    for path in _text_files():
        text = path.read_text(encoding="utf-8", errors="replace")
        for m in DOC_REF.finditer(text):
            n_refs += 1
            name, first, last = m.groups()
            where = f"{_rel(path)}: {m.group(0)!r}"
            if name not in sections:
                bad.append(f"{where}: no docs/{name}")
                continue
            bad += [f"{where}: no §{n}" for n in (first, last) if n and n not in sections[name]]
    assert n_refs > 20, f"only {n_refs} docs/ references found: is the pattern still right?"
    assert not bad, "references to missing docs sections:\n" + "\n".join(bad)


def test_bare_section_references_inside_a_page_exist() -> None:
    bad: list[str] = []
    for page in sorted(DOCS.glob("*.md")):
        if page.name == "README.md":
            continue  # the index lists other pages' sections
        own = _sections(page)
        for m in LOCAL_REF.finditer(page.read_text(encoding="utf-8")):
            bad += [f"{_rel(page)}: §{n}" for n in m.groups() if n and n not in own]
    assert not bad, "section references to missing sections of the same page:\n" + "\n".join(bad)


def test_benchmarks_references_exist() -> None:
    have = set(BENCH_HEADING.findall((ROOT / "BENCHMARKS.md").read_text(encoding="utf-8")))
    refs = [
        (p, r)
        for p in _text_files()
        for group in BENCH_REF.findall(p.read_text("utf-8"))
        for r in re.findall(r"D\.\d+", group)
    ]
    assert refs, "config descriptions should cite BENCHMARKS.md §D.<n> for their figures"
    bad = [f"{_rel(p)}: BENCHMARKS.md §{r}" for p, r in refs if r not in have]
    assert not bad, "references to missing BENCHMARKS.md sections:\n" + "\n".join(bad)


def test_the_old_design_is_not_cited_outside_docs() -> None:
    if not OLD_REFS_REPLACED:
        pytest.skip("waits for apply-design-refs.py to replace the old references at merge")
    me = Path(__file__).resolve()
    left = [
        f"{_rel(p)}:{i}: {line.strip()}"
        for p in _text_files()
        if DOCS not in p.parents and p.resolve() != me
        for i, line in enumerate(p.read_text(encoding="utf-8").splitlines(), 1)
        if OLD_NAME in line
    ]
    assert not left, f"old {OLD_NAME} references (cite docs/<file>.md §<n>):\n" + "\n".join(left)
