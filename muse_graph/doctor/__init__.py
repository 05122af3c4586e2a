"""``muse-graph doctor``: checks a new robot's log before any estimator runs (issue 20).

:func:`prepare` loads a recording and its robot, :func:`examine` runs the checks and returns a
:class:`Report` (rows of pass / warn / fail, and suggested config values).
"""

from muse_graph.doctor.report import Check, Report
from muse_graph.doctor.run import examine, prepare, with_robot

__all__ = ["Check", "Report", "examine", "prepare", "with_robot"]
