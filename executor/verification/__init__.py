"""The verification phases, composed: what a run checks before it claims anything.

:data:`PHASES` is the one place the default phases are put together and handed
to the executor (see :mod:`executor.core.phases` for where each kind is called):

* grounding, in order: spurious candidates ruled out (:mod:`executor.transient`),
  an ambiguity told apart by a sub-plan (:mod:`executor.identify`), a partial
  match verified (:mod:`executor.verify`);
* final, in order: the goal atoms checked (:mod:`executor.goal_check`), the last
  approach measured (:mod:`executor.settle`);
* report: how each goal atom is known (:func:`executor.goal_check.report_goal`).
"""

from __future__ import annotations

from executor.core.phases import Phases
from executor.goal_check import check_goal, report_goal
from executor.identify import disambiguate
from executor.settle import settle_last_approach
from executor.transient import rule_out
from executor.verify import verify_partial

#: The default verification phases of a run.
PHASES = Phases(
    grounding=(rule_out, disambiguate, verify_partial),
    final=(check_goal, settle_last_approach),
    report=report_goal,
)
