"""Output paths: checked before a command runs, written whole, never over what is not a file."""

import errno
import io
import os

import pytest

from executor.output_files import (
    OutputError,
    StreamOutput,
    check_figure,
    check_output,
    open_stream,
    write_output,
)


def test_a_new_file_and_an_existing_one_are_writable(tmp_path) -> None:
    check_output(tmp_path / "new.html", "--report")
    (tmp_path / "old.html").write_text("old")
    check_output(tmp_path / "old.html", "--report")
    assert sorted(os.listdir(tmp_path)) == ["old.html"]  # the probe is gone


@pytest.mark.parametrize(
    ("path", "said"),
    [
        ("/dev/null", "is a device"),
        ("/proc/x.html", "cannot write --report '/proc/x.html'"),
        ("/proc/self", "symbolic link"),
        ("/tmp", "is a directory"),
        ("/no/such/dir/x.html", "no directory for --report"),
        ("x.html/", "names a folder"),
        ("", "needs a file name"),
    ],
)
def test_what_is_not_a_file_to_write_is_refused_naming_the_flag(path, said) -> None:
    with pytest.raises(OutputError, match="--report") as error:
        check_output(path, "--report")
    assert said in str(error.value)


def test_a_symlink_is_refused_and_its_target_kept(tmp_path) -> None:
    (tmp_path / "target").write_text("kept")
    (tmp_path / "link").symlink_to(tmp_path / "target")
    with pytest.raises(OutputError, match="symbolic link"):
        write_output(tmp_path / "link", "--out", b"new")
    assert (tmp_path / "link").is_symlink()
    assert (tmp_path / "target").read_text() == "kept"


def test_a_figure_needs_an_image_suffix(tmp_path) -> None:
    check_figure(tmp_path / "f.PNG", "--plot")
    with pytest.raises(OutputError, match="--plot: a figure is written as"):
        check_figure(tmp_path / "f.gif", "--plot")


def test_a_file_is_replaced_whole_and_keeps_its_mode(tmp_path) -> None:
    path = tmp_path / "r.md"
    path.write_text("old")
    path.chmod(0o640)
    write_output(path, "--out", b"new")
    assert path.read_bytes() == b"new" and (path.stat().st_mode & 0o777) == 0o640
    assert os.listdir(tmp_path) == ["r.md"]


class FullDisk(io.StringIO):
    def write(self, text: str) -> int:
        raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC))


def test_a_stream_that_fails_keeps_its_error_for_the_end() -> None:
    stream = StreamOutput(FullDisk(), "--trace", "/mnt/full/t.jsonl")
    assert stream.write("a record\n") == 9  # the run goes on
    with pytest.raises(OutputError) as error:
        stream.close()
    assert str(error.value) == (
        "cannot write --trace '/mnt/full/t.jsonl': No space left on device"
    )


def test_a_failing_stream_closed_after_another_error_says_nothing() -> None:
    stream = StreamOutput(FullDisk(), "--trace", "t.jsonl")
    stream.write("x\n")
    stream.close(check=False)
    assert stream.error is not None


def test_trace_streams_to_dev_null_and_files_but_not_devices(tmp_path) -> None:
    open_stream(os.devnull, "--trace").close()
    stream = open_stream(tmp_path / "t.jsonl", "--trace")
    stream.write("{}\n")
    stream.close()
    assert (tmp_path / "t.jsonl").read_text() == "{}\n"
    with pytest.raises(OutputError, match="is a device"):
        open_stream("/dev/full", "--trace")
    (tmp_path / "link").symlink_to(tmp_path / "t.jsonl")
    with pytest.raises(OutputError, match="symbolic link"):
        open_stream(tmp_path / "link", "--trace")
