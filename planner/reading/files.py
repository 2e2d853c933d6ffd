"""Read a text file in bounded pieces: a time limit and a size limit both hold.

``Path.read_text()`` is one call into C: reading ``/dev/zero`` (or a huge file) runs
until memory is gone, and a time limit's alarm cannot interrupt it. :func:`read_text`
reads at most :data:`CHUNK` bytes at a time, so the alarm of
:func:`planner.deadline.time_limit` ends it between two pieces; it refuses a file
larger than :data:`MAX_BYTES`, one holding a NUL byte (binary), and one that is not
UTF-8, each in a line naming the file.
"""

from __future__ import annotations

from pathlib import Path

#: The largest file read (bytes): the public benchmarks' largest is 2.4 MB.
MAX_BYTES = 64 * 1024 * 1024

#: Bytes read at a time.
CHUNK = 1024 * 1024


class FileTextError(ValueError):
    """A file that cannot be read as text (the message names it)."""

    def __init__(self, path: str | Path, message: str) -> None:
        super().__init__(f"{path}: {message}")
        self.path = str(path)
        self.message = message


def read_text(path: str | Path, limit: int = MAX_BYTES) -> str:
    """Return the UTF-8 text of the file at ``path``, read in pieces.

    Args:
        path: The file (a pipe is read as it comes).
        limit: The most bytes it may hold.

    Raises:
        FileTextError: If it cannot be opened or read, is larger than ``limit``,
            holds a NUL byte or is not UTF-8.
    """
    pieces: list[bytes] = []
    size = 0
    try:
        with open(path, "rb") as stream:
            while True:
                piece = stream.read(CHUNK)
                if not piece:
                    break
                if b"\0" in piece:
                    raise FileTextError(path, "is not a text file (it holds NUL bytes)")
                size += len(piece)
                if size > limit:
                    raise FileTextError(
                        path, f"is larger than {limit // 2**20} MiB, the most read"
                    )
                pieces.append(piece)
    except OSError as error:
        raise FileTextError(path, error.strerror or "cannot be read") from None
    try:
        return b"".join(pieces).decode("utf-8")
    except UnicodeDecodeError as error:
        raise FileTextError(
            path, f"is not a text file (not UTF-8 at byte {error.start})"
        ) from None
