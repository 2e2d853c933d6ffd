"""The progress bar: on a terminal's stderr only, never on stdout."""

import io

from executor.progress import progress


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
