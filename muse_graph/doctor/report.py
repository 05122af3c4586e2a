"""The doctor's result: a list of checks (pass / warn / fail) and the config it suggests."""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Literal

import yaml

from muse_graph.config import set_dotted

Status = Literal["pass", "warn", "fail"]
STATUS_STYLE = {"pass": "green", "warn": "yellow", "fail": "bold red"}


@dataclass(frozen=True)
class Check:
    """One line of the doctor's table: what was checked, the verdict and why (units inline)."""

    name: str
    status: Status
    detail: str


@dataclass
class Report:
    """Every check in order, suggested config values by dotted key, figures written."""

    checks: list[Check] = field(default_factory=list)
    suggest: dict[str, Any] = field(default_factory=dict)
    figures: list[Path] = field(default_factory=list)

    def add(self, name: str, status: Status, detail: str) -> None:
        self.checks.append(Check(name, status, detail))

    @property
    def failed(self) -> bool:
        """True when any check failed (the command then exits 2)."""
        return any(c.status == "fail" for c in self.checks)

    def status_of(self, name: str) -> Status | None:
        """Status of the first check called ``name`` (None when it did not run)."""
        return next((c.status for c in self.checks if c.name == name), None)

    def snippet(self) -> str:
        """The suggested values as a nested YAML config ("" when there are none)."""
        if not self.suggest:
            return ""
        doc: dict[str, Any] = {}
        for key, value in self.suggest.items():
            set_dotted(doc, key, value)
        return yaml.safe_dump(doc, sort_keys=False, default_flow_style=None).rstrip()
