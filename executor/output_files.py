"""Files a command writes: checked before it runs, written whole or not at all.

:func:`check_output` is called for every output flag (``--report``, ``--mcap``,
``--out``, ``--plot``, ``--html``) before anything runs. It refuses, naming the
flag and the path, anything that exists and is not a regular file (a directory,
a device such as ``/dev/null``, a pipe), a symbolic link (what would be replaced
is the link, or written is its target: give the file's own path), a folder that
does not exist, and a folder where no file can be made. That last check creates
and removes a temporary file there: permission bits say nothing for root, for
whom ``os.access`` allows ``/proc`` too.

:func:`write_output` writes the bytes to a temporary file in the same folder and
renames it over the path, so an interruption or a full disk leaves the old file
(or none) rather than half of a new one; it checks the path again just before
the rename.

:func:`check_figure` also wants a figure's suffix to name an image format
(:data:`FIGURE_FORMATS`).

:func:`open_stream` opens ``--trace``, which is written as the run goes on: a
regular file, or a pipe, a terminal or ``/dev/null`` written in place.
"""

from __future__ import annotations

import errno
import os
import stat
import tempfile
from pathlib import Path
from typing import IO


class OutputError(ValueError):
    """An output path that cannot be written (the message names the flag and path)."""


def _kind(mode: int) -> str:
    """Return what a file of ``mode`` is, in words.

    >>> import stat
    >>> _kind(stat.S_IFDIR), _kind(stat.S_IFCHR), _kind(stat.S_IFIFO)
    ('a directory', 'a device', 'a pipe')
    """
    if stat.S_ISDIR(mode):
        return "a directory"
    if stat.S_ISCHR(mode) or stat.S_ISBLK(mode):
        return "a device"
    if stat.S_ISFIFO(mode):
        return "a pipe"
    if stat.S_ISSOCK(mode):
        return "a socket"
    return "not a regular file"


def _reason(error: OSError) -> str:
    return error.strerror or str(error)


def _check_name(path: str | Path, option: str) -> None:
    """Refuse an empty name, or one that ends in a separator (a folder's)."""
    text = os.fspath(path)
    if not text:
        raise OutputError(f"{option} needs a file name, got ''")
    if text.endswith(os.sep) or (os.altsep and text.endswith(os.altsep)):
        raise OutputError(f"{option} {text!r} names a folder, not a file to write")


def check_output(path: str | Path, option: str) -> None:
    """Refuse an output path that cannot be written as a new regular file.

    Args:
        path: The path the flag names.
        option: The flag, for the message (``--report``).

    Raises:
        OutputError: If the path exists and is not a regular file, is a
            symbolic link, or its folder is missing or takes no new file.
    """
    target = Path(path)
    shown = f"{option} {str(path)!r}"
    _check_name(path, option)
    try:
        mode = target.lstat().st_mode
    except FileNotFoundError:
        mode = None
    except OSError as error:
        raise OutputError(f"cannot write {shown}: {_reason(error)}") from None
    if mode is not None and stat.S_ISLNK(mode):
        raise OutputError(
            f"{shown} is a symbolic link (to {os.readlink(target)!r}); give the "
            "file's own path"
        )
    if mode is not None and not stat.S_ISREG(mode):
        raise OutputError(f"{shown} is {_kind(mode)}, not a file to write")
    folder = target.parent
    if not folder.is_dir():
        raise OutputError(f"no directory for {shown}")
    try:
        handle, probe = tempfile.mkstemp(prefix=f".{target.name}.", dir=folder)
    except OSError as error:
        raise OutputError(f"cannot write {shown}: {_reason(error)}") from None
    os.close(handle)
    os.unlink(probe)


def check_distinct(outputs: dict[str, str | Path | None]) -> None:
    """Refuse two output flags that name one file (the second would replace the first).

    Args:
        outputs: Flag -> its path (None: not given).

    Raises:
        OutputError: Naming both flags.

    >>> check_distinct({"--report": "a.html", "--mcap": "a.mcap", "--trace": None})
    >>> check_distinct({"--report": "run.x", "--mcap": "./run.x"})
    Traceback (most recent call last):
    ...
    executor.output_files.OutputError: --report and --mcap name the same file, './run.x'
    """
    seen: dict[str, str] = {}
    for option, path in outputs.items():
        if path is None or not os.fspath(path):
            continue
        key = os.path.realpath(path)
        if key in seen:
            raise OutputError(
                f"{seen[key]} and {option} name the same file, {os.fspath(path)!r}"
            )
        seen[key] = option


#: The image formats a figure is written in, by its path's suffix.
FIGURE_FORMATS = ("png", "svg", "pdf")


def figure_format(path: str | Path) -> str:
    """Return the image format a figure path's suffix names.

    >>> figure_format("sweep.PNG"), figure_format("fig.svg")
    ('png', 'svg')

    Raises:
        OutputError: For another suffix (or none).
    """
    suffix = Path(path).suffix.lower().lstrip(".")
    if suffix not in FIGURE_FORMATS:
        raise OutputError(
            f"a figure is written as {', '.join('.' + f for f in FIGURE_FORMATS)}; "
            f"got {str(path)!r}"
        )
    return suffix


def check_figure(path: str | Path, option: str) -> None:
    """Refuse a figure path as :func:`check_output` does, or with another suffix.

    Raises:
        OutputError: Naming the flag.
    """
    check_output(path, option)
    try:
        figure_format(path)
    except OutputError as error:
        raise OutputError(f"{option}: {error}") from None


def write_output(path: str | Path, option: str, data: bytes) -> Path:
    """Write ``data`` to ``path`` through a temporary file renamed over it.

    Args:
        path: The output's path (checked by :func:`check_output` before the run).
        option: Its flag, for messages.
        data: The whole file.

    Returns:
        The path written.

    Raises:
        OutputError: If the path became something else than a regular file, or
            the file cannot be written (a full disk, say): nothing is replaced.
    """
    check_output(path, option)
    target = Path(path)
    try:
        handle, temporary = tempfile.mkstemp(
            prefix=f".{target.name}.", dir=target.parent
        )
    except OSError as error:
        raise OutputError(
            f"cannot write {option} {str(path)!r}: {_reason(error)}"
        ) from None
    try:
        with os.fdopen(handle, "wb") as stream:
            stream.write(data)
        os.chmod(temporary, _file_mode(target))  # mkstemp made it private (0600)
        os.replace(temporary, target)
    except OSError as error:
        Path(temporary).unlink(missing_ok=True)
        raise OutputError(
            f"cannot write {option} {str(path)!r}: {_reason(error)}"
        ) from None
    except BaseException:
        Path(temporary).unlink(missing_ok=True)
        raise
    return target


def _file_mode(target: Path) -> int:
    """Return the mode a new file gets here (or the one ``target`` has)."""
    if target.exists():
        return target.stat().st_mode & 0o777
    umask = os.umask(0)
    os.umask(umask)
    return 0o666 & ~umask


def _stream_kind(mode: int, path: Path) -> bool:
    """Say whether an existing non-regular file is one a stream is written to."""
    if stat.S_ISFIFO(mode) or stat.S_ISSOCK(mode):
        return True
    if stat.S_ISCHR(mode):
        return os.path.samefile(path, os.devnull) or _is_terminal(path)
    return False


def _has_reader(path: Path) -> bool:
    """Say whether a process has the pipe at ``path`` open for reading."""
    try:
        fd = os.open(path, os.O_WRONLY | os.O_NONBLOCK)
    except OSError as error:
        if error.errno == errno.ENXIO:  # no reader
            return False
        raise OutputError(f"cannot write {str(path)!r}: {_reason(error)}") from None
    os.close(fd)
    return True


def _is_terminal(path: Path) -> bool:
    try:
        fd = os.open(path, os.O_WRONLY | os.O_NOCTTY | os.O_NONBLOCK)
    except OSError:
        return False
    try:
        return os.isatty(fd)
    finally:
        os.close(fd)


class StreamOutput:
    """A stream written as a run goes on that keeps its first error for the end.

    A write that fails (a full disk, a closed pipe) does not end the run in the
    middle of a step: the stream stops writing and :meth:`close` raises the
    error, naming the flag and path, once the run is over.

    Args:
        stream: The open text stream.
        option: Its flag.
        path: Its path as given.
    """

    def __init__(self, stream: IO[str], option: str, path: str | Path) -> None:
        self._stream = stream
        self._shown = f"{option} {str(path)!r}"
        self.error: OutputError | None = None

    def write(self, text: str) -> int:
        """Write ``text`` (nothing once a write has failed); return its length."""
        if self.error is None:
            try:
                self._stream.write(text)
            except OSError as error:
                self._failed(error)
        return len(text)

    def _failed(self, error: OSError) -> None:
        if self.error is None:
            self.error = OutputError(f"cannot write {self._shown}: {_reason(error)}")

    def close(self, *, check: bool = True) -> None:
        """Close the stream.

        Args:
            check: Raise the error of a write that failed (False: when another
                error is already on its way).

        Raises:
            OutputError: If a write (or the last flush) failed, and ``check``.
        """
        try:
            self._stream.close()
        except OSError as error:
            self._failed(error)
        if check and self.error is not None:
            raise self.error


def open_stream(path: str | Path, option: str) -> StreamOutput:
    """Open a file written as the run goes on (line-buffered, so it can be followed).

    A regular file (new, or replaced from its start), or a pipe, a socket, a
    terminal or ``/dev/null`` written in place (``/dev/stdout`` included); a
    symbolic link only to one of those.

    Raises:
        OutputError: For a directory, another device, a link to a regular file,
            a missing folder, a named pipe no process reads (opening it would
            wait for a reader), or a file that cannot be opened.
    """
    target = Path(path)
    shown = f"{option} {str(path)!r}"
    _check_name(path, option)
    try:
        final = target.stat().st_mode  # through links
    except FileNotFoundError:
        final = None
    except OSError as error:
        raise OutputError(f"cannot write {shown}: {_reason(error)}") from None
    if final is not None and not stat.S_ISREG(final):
        if not _stream_kind(final, target):
            raise OutputError(f"{shown} is {_kind(final)}, not a file to write")
        if stat.S_ISFIFO(final) and not _has_reader(target):
            raise OutputError(
                f"{shown} is a pipe no process reads (opening it would wait for one)"
            )
    elif target.is_symlink():
        raise OutputError(
            f"{shown} is a symbolic link (to {os.readlink(target)!r}); give the "
            "file's own path"
        )
    elif not target.parent.is_dir():
        raise OutputError(f"no directory for {shown}")
    try:
        # Line-buffered: each record is in the file as it happens (a trace is
        # read while the run goes on, `tail -f`, and kept if it is killed).
        stream = open(target, "w", encoding="utf-8", buffering=1)  # noqa: SIM115
    except OSError as error:
        raise OutputError(f"cannot write {shown}: {_reason(error)}") from None
    return StreamOutput(stream, option, path)
