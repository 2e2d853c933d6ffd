"""The verification phases, composed: what a run checks before it claims anything.

:data:`PHASES` is the one place the default phases are put together and handed
to the executor (see :mod:`executor.core.phases` for where each kind is called):

* grounding, in order: spurious candidates ruled out (:mod:`.transient`), an
  ambiguity told apart by a sub-plan (:mod:`.identify`, its sub-problem in
  :mod:`.subproblem`), a partial match verified (:mod:`.partial`, the
  candidate its readings single out in :mod:`.referent`);
* before a step: the goal atoms about what it takes into the hand checked
  (:func:`.goal_check.check_before_holding`);
* final, in order: the goal atoms checked (:mod:`.goal_check`), the last
  approach measured (:mod:`.settle`);
* report: how each goal atom is known (:func:`.goal_check.report_goal`).

What they share: how many readings decide (:mod:`.readings`), comparing the
candidates' readings (:mod:`.comparison`), the candidates in view and the search
for more (:mod:`.search`).
"""

from __future__ import annotations

from executor.core.phases import Phases
from executor.verification.goal_check import (
    check_before_holding,
    check_goal,
    report_goal,
)
from executor.verification.identify import disambiguate
from executor.verification.partial import verify_partial
from executor.verification.settle import settle_last_approach
from executor.verification.transient import rule_out

#: The default verification phases of a run.
PHASES = Phases(
    grounding=(rule_out, disambiguate, verify_partial),
    before=(check_before_holding,),
    final=(check_goal, settle_last_approach),
    report=report_goal,
)
