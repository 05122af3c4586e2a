"""References to the design reference (docs/) and to BENCHMARKS.md resolve to real sections,
and what the docs name exists in the code.

Code, tests, configs and the docs themselves cite sections as ``docs/<file>.md §<n>`` (or a
range ``§<a>–<b>``); inside a docs page a bare ``§<n>`` means a section of that page. Config
descriptions cite ``BENCHMARKS.md §D.<n>``. Each must name an existing file and a heading
numbered so. The old starting design is cited nowhere outside docs/ any more.

The design reference and the READMEs must match the code: every full config key they name
(`` `frontend.slip.v_slip` ``) is a key of the schema, every repository path they name exists,
and every estimator name and command is listed where the interfaces page and the README list
them.
"""

from __future__ import annotations

import re
import typing
from collections.abc import Iterator
from pathlib import Path

import pytest
from pydantic import BaseModel

from muse_graph.config import ESTIMATORS, Config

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


# The pages that describe the code to its users: the design reference and the READMEs.
DESCRIBING = (*sorted(DOCS.glob("*.md")), ROOT / "README.md", ROOT / "data" / "README.md")
TOP_SECTIONS = tuple(Config.model_fields)
# `frontend.slip.v_slip`, optionally `--set …=value` or `key: value`, but not a file name.
CONFIG_KEY = re.compile(
    rf"`(?:--set )?((?:{'|'.join(TOP_SECTIONS)})(?:\.[A-Za-z_]\w*)+)(?:\s*[=:][^`]*)?`"
)
REPO_DIRS = "muse_graph|factors|tests|configs|data|benchmarks|experiments"
REPO_PATH = re.compile(rf"`((?:{REPO_DIRS})/[\w./-]*)`")


def _key_exists(parts: list[str]) -> bool:
    """Whether a dotted config key names a field of the schema (a dict field takes any rest)."""
    model: type[BaseModel] = Config
    for i, part in enumerate(parts):
        field = model.model_fields.get(part)
        if field is None:
            return False
        members = (field.annotation, *typing.get_args(field.annotation))
        sub = [a for a in members if isinstance(a, type) and issubclass(a, BaseModel)]
        if sub:
            model = sub[0]
            continue
        is_dict = any(typing.get_origin(a) is dict or a is dict for a in members)
        return i == len(parts) - 1 or is_dict
    return True


def test_config_keys_named_in_the_docs_exist() -> None:
    bad, n_keys = [], 0
    for page in DESCRIBING:
        for m in CONFIG_KEY.finditer(page.read_text(encoding="utf-8")):
            key = m.group(1)
            if key.endswith((".py", ".md", ".yaml")):
                continue  # a file such as simulate/sensors.py
            n_keys += 1
            if not _key_exists(key.split(".")):
                bad.append(f"{_rel(page)}: {m.group(0)}")
    assert n_keys > 50, f"only {n_keys} config keys found in the docs: is the pattern still right?"
    assert not bad, "config keys the docs name but muse_graph/config.py lacks:\n" + "\n".join(bad)


def test_the_key_check_rejects_a_wrong_key() -> None:
    assert _key_exists(["frontend", "calibration", "search_s"])
    assert _key_exists(["dataset", "simulate", "options", "slippery_start"])  # a dict's key
    assert not _key_exists(["backend", "imu", "acc_noise_density"]), "moved to sensors.imu"
    assert not _key_exists(["frontend", "slip", "v_slip", "x"]), "a leaf has no children"


def test_repository_paths_named_in_the_docs_exist() -> None:
    missing = [
        f"{_rel(page)}: {m.group(1)}"
        for page in DESCRIBING
        for m in REPO_PATH.finditer(page.read_text(encoding="utf-8"))
        if not (ROOT / m.group(1).rstrip("/")).exists()
    ]
    assert not missing, "paths named in the docs that the repository lacks:\n" + "\n".join(missing)


def test_every_estimator_and_command_is_listed() -> None:
    interfaces = (DOCS / "interfaces.md").read_text(encoding="utf-8")
    table = interfaces.split("### 4.1", 1)[1].split("###", 1)[0]
    unlisted = [n for n in ESTIMATORS if f"`{n}`" not in table]
    assert not unlisted, f"docs/interfaces.md §4.1 does not list estimators {unlisted}"
    from muse_graph.cli import app

    commands = sorted(
        c.name or c.callback.__name__.removesuffix("_cmd")
        for c in app.registered_commands
        if c.callback
    )
    assert len(commands) >= 9, f"expected the 9 muse-graph commands, found {commands}"
    readme = (ROOT / "README.md").read_text(encoding="utf-8")
    in_readme = set(re.findall(r"^\| `([a-z]+)[ `]", readme, re.M))  # the command table's rows
    span = re.search(r"`muse-graph ([a-z |]+)`", interfaces.split("## 6.", 1)[1])
    in_interfaces = set(span.group(1).split(" | ")) if span else set()
    for where, listed in (("README.md", in_readme), ("docs/interfaces.md §6", in_interfaces)):
        absent = [c for c in commands if c not in listed]
        assert not absent, f"{where} does not list the commands {absent}"
