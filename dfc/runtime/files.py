"""Output files that survive faults: an exclusive lock per output, writes by temporary name and rename,
space reserved before HDF5 writes into it, and checksums.

What goes wrong with an output is a user's problem (a full disk, a read-only directory, a second
writer), so it is reported as ``FileError``: ``FILE: error: what happened`` with a hint, no traceback.
"""

from __future__ import annotations

import errno
import hashlib
import os
from pathlib import Path
from typing import BinaryIO, Callable, Optional

from dfc.lang.diagnostics import DiagnosticError, Diagnostics, Location

FULL = (errno.ENOSPC, errno.EDQUOT, errno.EFBIG)
"""errno values that mean "no room": the disk is full, a quota is reached, the file is too big."""


class FileError(DiagnosticError, ValueError):
    """A file that cannot be written or read: ``FILE: error: message`` with a hint (a user error)."""

    def __init__(self, message: str, file: str | Path = "", hint: str = ""):
        diag = Diagnostics()
        diag.error(message, Location(str(file)), hint=hint)
        self.file = str(file)
        self.message = message
        super().__init__(diag)

    def __reduce__(self):  # picklable (a sweep worker may hand one back)
        return (type(self), (self.message, self.file, self.diagnostics.items[0].hint))


def os_reason(exc: BaseException) -> str:
    """What an OS error means for an output, in words: ``disk full (No space left on device)``."""
    number = getattr(exc, "errno", None)
    text = os.strerror(number) if isinstance(number, int) else str(exc)
    if number in FULL:
        return f"disk full ({text})"
    if number in (errno.EACCES, errno.EPERM):
        return f"permission denied ({text})"
    if number == errno.EROFS:
        return f"read-only file system ({text})"
    return text


WRITABLE_HINT = "write it to a directory you can write to, on a disk with free space"


def check_writable(path: Path, what: str) -> None:
    """``FileError`` unless ``path`` can be created or replaced (its directory exists or can be made,
    and is writable): checked before a run so it does not fail at its end."""
    if path.parent.exists() and not path.parent.is_dir():
        raise FileError(f"cannot write the {what} here: {path.parent} is a file, not a directory", path, WRITABLE_HINT)
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise FileError(f"cannot write the {what} here: {os_reason(exc)}", path, WRITABLE_HINT) from None
    if path.is_dir():
        raise FileError(f"cannot write the {what} here: it is a directory", path, "give a file name")
    if not os.access(path.parent, os.W_OK):
        reason = "read-only file system" if _read_only(path.parent) else "permission denied"
        raise FileError(f"cannot write the {what} here: {reason} ({path.parent})", path, WRITABLE_HINT)


def _read_only(directory: Path) -> bool:
    try:
        return bool(os.statvfs(directory).f_flag & os.ST_RDONLY)
    except OSError:
        return False


def replace_atomically(path: Path, write: Callable[[BinaryIO], None]) -> None:
    """Write ``path`` through ``write(stream)`` into a temporary file beside it, synced, then renamed over
    ``path``: a reader sees the old file or the whole new one, never a part. A failure removes the
    temporary file and raises what it raised (``OSError`` for a full disk)."""
    tmp = path.with_name(f".{path.name}.{os.getpid()}.tmp")
    try:
        with open(tmp, "wb") as stream:
            write(stream)
            stream.flush()
            os.fsync(stream.fileno())
        os.replace(tmp, path)
    except BaseException:
        tmp.unlink(missing_ok=True)
        raise


def write_atomically(path: Path, write: Callable[[BinaryIO], None], what: str) -> None:
    """``replace_atomically``, with an OS error (no room, no permission) as ``FileError``."""
    path = Path(path)
    check_writable(path, what)
    try:
        replace_atomically(path, write)
    except OSError as exc:
        raise FileError(f"cannot write the {what}: {os_reason(exc)}; nothing was written", path, WRITABLE_HINT) from None


class OutputLock:
    """An exclusive lock on an output: ``flock`` on ``FILE.lock`` beside it, held while the output is
    written. The kernel drops it when the holder dies, so a lock file left by a killed run does not block
    the next one; the holder removes the file (while it still holds the lock) when done."""

    def __init__(self, target: Path, what: str = "output"):
        self.path = target.with_name(target.name + ".lock")
        self.fd: Optional[int] = None
        try:
            import fcntl
        except ImportError:  # not a POSIX system: no lock
            return
        while True:
            try:
                fd = os.open(self.path, os.O_RDWR | os.O_CREAT, 0o644)
            except OSError as exc:
                raise FileError(f"cannot write the {what} here: {os_reason(exc)}", target, WRITABLE_HINT) from None
            try:
                fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
            except OSError:
                holder = os.pread(fd, 32, 0).decode("ascii", "replace").strip() or "?"
                os.close(fd)
                raise FileError(
                    f"another process (pid {holder}) is writing this {what}; a second writer would mix the two runs",
                    target,
                    "wait for it to finish (or stop it), or write to another file",
                ) from None
            if _same_file(fd, self.path):  # not a lock file its previous holder has just removed
                break
            os.close(fd)
        os.ftruncate(fd, 0)
        os.pwrite(fd, f"{os.getpid()}\n".encode(), 0)
        self.fd: Optional[int] = fd

    def release(self) -> None:
        if self.fd is None:
            return
        try:
            self.path.unlink(missing_ok=True)
        except OSError:
            pass
        os.close(self.fd)
        self.fd = None


def _same_file(fd: int, path: Path) -> bool:
    try:
        return os.stat(path).st_ino == os.fstat(fd).st_ino
    except FileNotFoundError:
        return False


def reserve(fd: int, offset: int, nbytes: int, directory: Path) -> Optional[OSError]:
    """Allocate ``nbytes`` of disk from ``offset`` on (``posix_fallocate``; already allocated parts cost
    nothing); the error if there is no room. Where the file system cannot allocate ahead, its free space
    is compared instead."""
    if nbytes <= 0:
        return None
    try:
        os.posix_fallocate(fd, offset, nbytes)
        return None
    except OSError as exc:
        if exc.errno in FULL:
            return exc
        if exc.errno not in (errno.EOPNOTSUPP, errno.EINVAL, errno.ENOSYS):
            return exc
    except AttributeError:  # no posix_fallocate (macOS)
        pass
    stat = os.statvfs(directory)
    return None if stat.f_bavail * stat.f_frsize >= nbytes else OSError(errno.ENOSPC, os.strerror(errno.ENOSPC))


HDF5_SIGNATURE = b"\x89HDF\r\n\x1a\n"


def hdf5_allocated_end(path: Path) -> Optional[int]:
    """The end of the space an HDF5 file uses (its superblock's end-of-file address; versions 2 and 3 with
    8-byte addresses, as h5py writes with ``libver="latest"``), or None if not found."""
    try:
        with open(path, "rb") as fh:
            head = fh.read(48)
    except OSError:
        return None
    if len(head) < 48 or head[:8] != HDF5_SIGNATURE or head[8] not in (2, 3) or head[9] != 8:
        return None
    base = int.from_bytes(head[12:20], "little")
    return base + int.from_bytes(head[28:36], "little") if base == 0 else None


def trim_hdf5(path: Path) -> None:
    """Cut off the space reserved past the end an HDF5 file uses (after it is closed)."""
    end = hdf5_allocated_end(path)
    try:
        if end is not None and 0 < end < path.stat().st_size:
            os.truncate(path, end)
    except OSError:
        pass


def file_digest(path: Path, chunk: int = 1 << 20) -> str:
    """``sha256:HEX``: the SHA-256 of a file, read in 1 MiB blocks (≈ 0.3 s for 200 MB here)."""
    digest = hashlib.sha256()
    with open(path, "rb") as fh:
        while block := fh.read(chunk):
            digest.update(block)
    return "sha256:" + digest.hexdigest()
