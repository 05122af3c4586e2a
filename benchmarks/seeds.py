"""Seed protocol (issue 15): development seeds and report seeds are disjoint.

Rule: tune, debug and choose defaults on ``DEV_SEEDS`` only. ``REPORT_SEEDS`` are used only for
the tables of ``make bench`` (BENCHMARKS.md); no default, threshold or tuning choice is ever made
by looking at results on them, so the reported figures are not fitted to their own test data.
"""

from __future__ import annotations

DEV_SEEDS = range(0, 50)
REPORT_SEEDS = tuple(range(1000, 1020))

__all__ = ["DEV_SEEDS", "REPORT_SEEDS"]
