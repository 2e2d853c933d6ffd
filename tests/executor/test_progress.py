"""The progress bar: on a terminal's stderr only, never on stdout."""

import io
import time

from executor.progress import StepProgress, progress


class FakeTerminal(io.StringIO):
    def isatty(self) -> bool:
        return True


def test_off_a_terminal_nothing_is_drawn(capsys) -> None:
    stream = io.StringIO()
    with progress(3, "runs", stream) as advance:
        for _ in range(3):
            advance(note="x")
    assert stream.getvalue() == ""
    with progress(2, "runs") as advance:  # stderr under pytest is not a terminal
        advance(2)
    assert capsys.readouterr() == ("", "")


def test_on_a_terminal_the_bar_goes_to_that_stream_only(capsys) -> None:
    stream = FakeTerminal()
    with progress(4, "books", stream) as advance:
        advance(4, "book4")
    assert "books" in stream.getvalue()
    assert capsys.readouterr().out == ""


def wait_for(condition, seconds: float = 10.0) -> bool:
    deadline = time.monotonic() + seconds
    while time.monotonic() < deadline and not condition():
        time.sleep(0.01)
    return condition()


def test_a_run_line_appears_after_its_delay_setting_up_then_counting_steps() -> None:
    stream = FakeTerminal()
    line = StepProgress("traffic: plan steps", delay=0.0, stream=stream)
    assert wait_for(lambda: "setting up" in stream.getvalue())
    line.start(2)
    line.record({"kind": "step", "action": "follow car1 west under-bridge"})
    line.record({"kind": "anchoring"})
    assert wait_for(lambda: "follow car1 west under-bridge" in stream.getvalue())
    line.close()
    assert "1/2" in stream.getvalue()


def test_a_short_run_shows_no_line() -> None:
    stream = FakeTerminal()
    line = StepProgress("suitcase: plan steps", delay=60.0, stream=stream)
    line.start(3)
    line.close()
    assert stream.getvalue() == ""
    off = io.StringIO()  # not a terminal: never a line
    StepProgress("x", delay=0.0, stream=off).close()
    assert off.getvalue() == ""
