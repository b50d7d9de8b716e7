"""The campaign folder's files: their names, and how closure writes them.

Every write is whole or nothing (`write_atomic`), never through a symbolic link (`check_folder`,
`open_nofollow`), and an OSError names the file it was about (`naming`).
"""

from __future__ import annotations

import contextlib
import os
import stat
import tempfile

LOG, PARAMS = "log.jsonl", "campaign.json"
REJECTED = "log.rejected"
#: what closure writes in a campaign folder (and "cases/"): never through a symbolic link
OURS = (PARAMS, LOG, REJECTED, "summary.json", "summary.md", "agreement.png", "margins.png", "throughput.png")
_NOFOLLOW = getattr(os, "O_NOFOLLOW", 0)


def write_atomic(path, data):
    """Write a whole file (str or bytes) or nothing: a fresh temporary file in the same folder
    (created with O_EXCL, so never through a link someone left there), fsynced, renamed over `path`
    (a rename replaces a link at `path` itself, never its target)."""
    folder = os.path.dirname(os.path.abspath(path))
    with naming(path):
        fd, tmp = tempfile.mkstemp(dir=folder, prefix=f".{os.path.basename(path)}.", suffix=".tmp")
        try:
            os.fchmod(fd, 0o644)
            with os.fdopen(fd, "wb") as fh:
                fh.write(data.encode("utf-8") if isinstance(data, str) else data)
                fh.flush()
                os.fsync(fh.fileno())
            os.replace(tmp, path)
        except BaseException:
            with contextlib.suppress(OSError):
                os.unlink(tmp)
            raise
    try:
        fd = os.open(folder, os.O_RDONLY)
    except OSError:
        return
    try:
        os.fsync(fd)
    except OSError:
        pass
    finally:
        os.close(fd)


def check_folder(out):
    """FileError unless every name closure writes in `out` is absent or a regular file (cases/: a
    folder); a symbolic link there would make closure write or append wherever it points."""
    from closure.testing.case import FileError

    for name in OURS + ("cases",):
        p = os.path.join(out, name)
        try:
            mode = os.lstat(p).st_mode
        except FileNotFoundError:
            continue
        except OSError as exc:
            raise FileError(f"{p}: cannot read it ({exc.strerror or exc})") from None
        if stat.S_ISLNK(mode):
            raise FileError(f"{p} is a symbolic link: closure never follows links in a campaign folder "
                            "(it would write where the link points); remove it")
        if not (stat.S_ISDIR(mode) if name == "cases" else stat.S_ISREG(mode)):
            raise FileError(f"{p} is not a regular {'folder' if name == 'cases' else 'file'}: "
                            "not part of a closure campaign; remove it")


def open_nofollow(path, flags, mode="rb"):
    """A file object for `path`, refusing a symbolic link (O_NOFOLLOW) and anything but a regular
    file (a FIFO is opened without blocking, then refused)."""
    from closure.testing.case import FileError

    fd = os.open(path, flags | _NOFOLLOW | os.O_NONBLOCK, 0o644)
    try:
        if not stat.S_ISREG(os.fstat(fd).st_mode):
            raise FileError(f"{path} is not a regular file: not part of a closure campaign")
        os.set_blocking(fd, True)
        return os.fdopen(fd, mode) if "b" in mode else os.fdopen(fd, mode, encoding="utf-8")
    except BaseException:
        os.close(fd)
        raise


@contextlib.contextmanager
def naming(path):
    """OSErrors inside name `path` (a failed write or fsync does not say which file it was)."""
    try:
        yield
    except OSError as exc:
        if exc.filename is None:
            raise OSError(exc.errno, exc.strerror or str(exc), path) from None
        raise
