"""Resolution: plan symbols to anchors, over the head camera's images.

:class:`~executor.resolution.resolver.Resolver` holds one run's anchors and
images: Find the first time (:mod:`.find`), the tracked anchor while it is
current, Reacquire once it is obsolete, relations in ``relative`` mode
(:mod:`.relative`) and accuracy-driven acquisition in ``accuracy`` mode
(:mod:`.accuracy`). What it builds on: the images (:mod:`.camera`), the places
other anchors claim (:mod:`.claims`), the priors of where to look
(:mod:`.priors`), the places where sensing established an identity
(:mod:`.places`), the trace fields of an anchoring event (:mod:`.records`), the
images that showed an expected place empty (:mod:`.absence`).
"""

#: What a failure's cause says of an object seen neither where it was expected
#: nor anywhere the robot looked: a claim about the world, which the sweep's
#: truth checks (``executor.experiments.robustness.truth.gone_denied``).
GONE = "(gone, or out of sight)"


class ResolutionError(RuntimeError):
    """A symbol could not be anchored (nothing matches its description)."""


class IdentityLost(ResolutionError):
    """What established a symbol's identity no longer holds: it must be found anew.

    The object is not at the place where its identity was sensed, and the robot
    did not see it since (a person may have moved or swapped it), or a skill
    that acted on it found nothing there.

    Attributes:
        symbol: The symbol.
    """

    def __init__(self, symbol: str, message: str) -> None:
        super().__init__(message)
        self.symbol = symbol


class AnchorConflict(ResolutionError):
    """Another symbol's anchor holds what may be this symbol's object, off its own place.

    Find found nothing for ``symbol``, but left out a percept matching it at its
    expected place because ``claimant``'s anchor holds it, and that anchor lies
    away from where the world model expects the claimant: its grounding may be
    wrong (a look-alike taken on the way), and what was sensed through it may be
    of this symbol's object.

    Attributes:
        symbol: The symbol not found.
        claimant: The symbol whose anchor holds the percept.
    """

    def __init__(self, symbol: str, claimant: str, message: str) -> None:
        super().__init__(message)
        self.symbol = symbol
        self.claimant = claimant
