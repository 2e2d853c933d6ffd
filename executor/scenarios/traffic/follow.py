"""The ``follow`` skill: keep a car anchored, frame by frame, along one road edge.

Seed 001, Section 4.2. Every head-camera cycle the helicopter flies toward where the
anchor says the car will be, takes one image, and updates the anchor:

* **Track** while the car is being tracked (Kalman predict-update, with the
  symbolic constraints of the anchoring manager consulted on every candidate
  percept). A frame without an acceptable percept updates the anchor by prediction
  only (status PREDICTED; its covariance grows).
* **Reacquire** once the anchor has been predicted only for ``track_horizon``
  seconds: continuous tracking has failed, so the manager's longer-horizon
  prediction (its symbolic hook: "it reappears at the far end of the bridge") and
  the remembered signature decide, until a percept re-grounds the anchor.

The action ends when the anchor's estimate reaches the edge's end node in a frame
that saw the car: an anchor only predicted there claims nothing (the car may have
stopped, or left the road, unseen), so the skill follows on; an end node a bridge
hides from the camera is reached by prediction. A follow that loses the car says
where a car percept on its road that the anchor did not take was seen in the last
``recent`` seconds, and why it was not taken
(:mod:`executor.scenarios.traffic.sightings`); with none, it says the car is gone,
or out of sight, when the car has been unseen for ``recent`` seconds at least (or
its prediction went past the road's end unseen). Each frame
is reported to an optional observer as a :class:`FrameRecord`, and runs of alike
frames are summarised in the trace (kind ``follow``).
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np

import anchoring
import worlds
from executor.core.outcome import GONE
from executor.scenarios.traffic.checks import require_positive
from executor.scenarios.traffic.roads import RoadMap, RoadMapError, Segment
from executor.scenarios.traffic.sightings import Sightings, account, on_road
from executor.skills import SkillCall, SkillContext, SkillError, SkillResult

#: The modality of a frame: updated by Track, or by Reacquire.
BY_TRACK = "track"
BY_REACQUIRE = "reacquire"


@dataclass(frozen=True, slots=True)
class FollowParams:
    """Configuration of the follow skill.

    Attributes:
        frame_period: World seconds between two head-camera images.
        max_speed: The helicopter's speed (m/s): how far it may fly in one frame.
        track_horizon: Seconds of prediction-only updates after which continuous
            tracking counts as failed and Reacquire takes over (1 s: ten frames at
            10 Hz without an acceptable percept).
        arrive_tolerance: The car has reached the end node when its estimate is
            this close to it along the edge (m).
        min_speed: Slowest plausible car (m/s): the action fails if the edge takes
            longer than its length at this speed.
        off_road: The action fails once the anchor's estimate is this far from the
            edge (m): whatever it follows then is not on the car's road.
        recent: How long before a failure a car percept seen on the car's road
            and not taken stops the failure from saying the car is gone (s): an
            older sighting says nothing of the car's present place (it may have
            been the car itself, before it left the road).
    """

    frame_period: float = 0.1
    max_speed: float = 15.0
    track_horizon: float = 1.0
    arrive_tolerance: float = 0.5
    min_speed: float = 1.0
    off_road: float = 10.0
    recent: float = 2.0

    def __post_init__(self) -> None:
        require_positive(
            self,
            "frame_period",
            "max_speed",
            "track_horizon",
            "arrive_tolerance",
            "min_speed",
            "off_road",
            "recent",
        )


@dataclass(frozen=True, slots=True)
class FrameRecord:
    """What one head-camera cycle of the follow skill did.

    Attributes:
        time: World time of the image.
        symbol: The followed car.
        modality: ``"track"`` or ``"reacquire"``.
        status: The anchor's status after the update.
        used: Id of the percept the anchor was updated with, or None (prediction).
        grounded_on: Id of the anchor's current percept (the last one used).
        vetoes: Reasons the constraints gave for refusing percepts this frame.
        position: The anchor's estimated (x, y) after the update.
        sd: Square root of the largest planar position variance (m).
        percepts: How many percepts the image held.
    """

    time: float
    symbol: str
    modality: str
    status: str
    used: str | None
    grounded_on: str | None
    vetoes: tuple[str, ...]
    position: tuple[float, float]
    sd: float
    percepts: int


@dataclass(frozen=True, slots=True)
class Follow:
    """The follow skill (``follow ?car ?from ?to``) over a road map.

    Attributes:
        roads: The road map the edges come from.
        params: Timing and motion.
        on_frame: Called with every frame's record (e.g. an evaluator).
        sightings: The run's car percepts on a followed car's road that its
            anchor did not take (runtime state, kept across follow actions).
    """

    roads: RoadMap
    params: FollowParams = FollowParams()
    on_frame: Callable[[FrameRecord], None] | None = None
    sightings: Sightings = field(default_factory=Sightings)

    def __call__(self, ctx: SkillContext, call: SkillCall) -> SkillResult:
        """Follow the car along the edge until its anchor reaches the end node."""
        if len(call.args) != 3:
            raise SkillError(f"follow takes a car and two nodes, got {call.args}")
        car, start, end = call.args
        try:
            edge = self.roads.edge(start, end)
        except RoadMapError as error:
            raise SkillError(str(error)) from None
        manager, world = ctx.manager, ctx.world
        if manager is None:
            raise SkillError("follow is registered without tracks=True")
        category = ctx.table.types[car]
        deadline = world.time + edge.length / self.params.min_speed
        summary = _Summary(ctx, car)
        frames = 0
        # Arrival is seen, not predicted, unless a bridge hides the end node
        # from above (there the car can only be predicted).
        hidden_end = self._hidden_end(edge)
        while True:
            anchor = manager[car]
            if (
                anchor.status is anchoring.AnchorStatus.OBSOLETE
                or anchor.position is None
            ):
                summary.flush()
                return SkillResult(
                    False,
                    f"lost {car} (unseen for {anchor.unseen_for:.1f} s)"
                    + self._lost(car, anchor, world.time),
                )
            if edge.along(
                anchor.position
            ) >= edge.length - self.params.arrive_tolerance and (
                hidden_end or anchor.status is not anchoring.AnchorStatus.PREDICTED
            ):
                break
            if edge.distance(anchor.position) > self.params.off_road:
                summary.flush()
                if anchor.status is anchoring.AnchorStatus.PREDICTED:
                    past = edge.along(anchor.position) >= edge.length
                    return SkillResult(
                        False,
                        f"lost {car}: unseen for {anchor.unseen_for:.1f} s, its "
                        f"prediction left the road from {start} to {end}"
                        + (f" past {end}" if past else "")
                        + self._lost(car, anchor, world.time, past),
                    )
                return SkillResult(
                    False, f"the anchor of {car} left the road from {start} to {end}"
                )
            if world.time > deadline:
                summary.flush()
                return SkillResult(False, f"{car} did not reach {end} in time")
            self._fly(world, anchor)
            record = self._cycle(ctx, car, category)
            frames += 1
            summary.add(record)
            if self.on_frame is not None:
                self.on_frame(record)
        summary.flush()
        # The anchor was updated in every frame, during the flight: moving did not
        # leave it stale, so the move is not reported to the context rules.
        return SkillResult(True, f"followed {car} to {end} in {frames} frames")

    def _lost(
        self, car: str, anchor: anchoring.Anchor, now: float, past: bool = False
    ) -> str:
        """Return what a lost car's failure says of where the car may be.

        The car percepts seen on its road lately and not taken, if any (one of
        them may be the car). Otherwise the car is said gone, or out of sight,
        when the robot's images back it: the prediction went past the road's
        end unseen, or every image of the last ``recent`` seconds came after
        the anchor's last grounding and held no car on its road. A car lost
        sooner after its last sighting is said lost only: so few images say
        nothing of where it is.
        """
        recent = self.sightings.since(
            car, anchor.time_grounded, now - self.params.recent
        )
        if recent:
            return account(car, recent)
        return f" {GONE}" if past or anchor.unseen_for >= self.params.recent else ""

    def _hidden_end(self, edge: Segment) -> bool:
        """Return True if a bridge hides the edge's end node from the camera."""
        for bridge in self.roads.bridges:
            span = bridge.hidden_span(edge) if bridge.over == edge.road else None
            if (
                span is not None
                and span[1] >= edge.length - self.params.arrive_tolerance
            ):
                return True
        return False

    def _fly(self, world, anchor: anchoring.Anchor) -> None:
        """Fly toward where the car will be at the next image; wait for the image."""
        assert anchor.state is not None
        period = self.params.frame_period
        t0 = world.time
        pose = world.pose_belief()
        target = anchor.state.position[:2] + anchor.state.velocity[:2] * period
        step = target - np.array([pose.x, pose.y])
        reach = self.params.max_speed * period
        norm = float(np.linalg.norm(step))
        if norm > reach:
            step *= reach / norm
        if norm > 1e-6:
            world.apply(
                worlds.MoveTo(
                    worlds.Pose2D(pose.x + step[0], pose.y + step[1], pose.yaw)
                )
            )
        rest = t0 + period - world.time
        if rest > 0.0:
            world.apply(worlds.Wait(rest))

    def _cycle(self, ctx: SkillContext, car: str, category: str) -> FrameRecord:
        """Take one image and update the anchor by Track or by Reacquire."""
        manager, take = ctx.manager, ctx.image
        assert manager is not None and take is not None  # checked in __call__
        image = take(category)
        now, percepts = image.time, image.percepts
        anchor = manager[car]
        dt = max(now - anchor.time, 0.0)
        tracking = (
            anchor.status
            in (
                anchoring.AnchorStatus.GROUNDED,
                anchoring.AnchorStatus.TRACKED,
            )
            or anchor.unseen_for + dt < self.params.track_horizon
        )
        if tracking:
            outcome = manager.track_all(percepts, dt)[car]
        else:
            outcome = manager.reacquire(percepts, dt, [car])[car]
        new = outcome.anchor
        assert new.state is not None
        road = self.roads.car_roads.get(car)
        if road is not None:
            self.sightings.note(
                car,
                new.time_grounded,
                on_road(
                    self.roads,
                    road,
                    percepts,
                    outcome.percept_id,
                    {v.percept_id: v.reason for v in outcome.vetoes},
                    now,
                    self.params.off_road,
                ),
            )
        cov = new.state.position_cov[:2, :2]
        return FrameRecord(
            time=now,
            symbol=car,
            modality=BY_TRACK if tracking else BY_REACQUIRE,
            status=new.status.value,
            used=outcome.percept_id,
            grounded_on=None if new.percept is None else new.percept.id,
            vetoes=tuple(v.reason for v in outcome.vetoes),
            position=(float(new.state.position[0]), float(new.state.position[1])),
            sd=float(math.sqrt(max(np.linalg.eigvalsh(cov).max(), 0.0))),
            percepts=len(percepts),
        )


class _Summary:
    """Runs of alike frames, written to the trace as one ``follow`` record each."""

    def __init__(self, ctx: SkillContext, car: str) -> None:
        self.ctx, self.car = ctx, car
        self.run: list[FrameRecord] = []

    def add(self, record: FrameRecord) -> None:
        key = (record.modality, record.status)
        if self.run and (self.run[-1].modality, self.run[-1].status) != key:
            self.flush()
        self.run.append(record)

    def flush(self) -> None:
        if not self.run:
            return
        first, last = self.run[0], self.run[-1]
        vetoes = [v for r in self.run for v in r.vetoes]
        what = {
            "tracked": "tracked",
            "predicted": "predicted only",
            "grounded": "reacquired",
            "obsolete": "lost",
        }.get(last.status, last.status)
        text = (
            f"{self.car} {what} by {first.modality}, {len(self.run)} frame"
            f"{'s' if len(self.run) > 1 else ''}, now at "
            f"({last.position[0]:.1f}, {last.position[1]:.1f}) ± {last.sd:.2f} m"
        )
        if vetoes:
            text += f"; {len(vetoes)} percept{'s' if len(vetoes) > 1 else ''} "
            text += f"vetoed: {vetoes[0]}"
        self.ctx.trace.emit(
            "follow",
            last.time,
            symbol=self.car,
            start=first.time,
            modality=first.modality,
            status=last.status,
            frames=len(self.run),
            vetoes=len(vetoes),
            summary=text,
        )
        self.run = []
