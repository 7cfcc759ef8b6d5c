"""Writing files so that nothing is lost.

- Every file PROSIM writes is written under a temporary name in its own folder and renamed
  into place (:func:`replacing`): ``os.replace`` is atomic on one file system, so a reader,
  or an interrupted run, sees the earlier file whole or the new one whole, never a part.
- A file is overwritten only when asked (:func:`refuse_overwrite`).
- A run folder is written by one run at a time (:class:`FolderClaim`: a lock file holding
  the writer's pid; a claim left by a process that is gone is taken over).
- What a run wrote is listed with its checksums (:func:`checksum`), so that a file that does
  not belong to its report can be told (:func:`listed_checksum`).
"""
from __future__ import annotations

import hashlib
import json
import os
import re
import secrets
import time
import zipfile
from contextlib import contextmanager
from pathlib import Path

import numpy as np

from .errors import FileError, ProsimError

LOCK = ".prosim-lock"
PART = ".part-"          # in the names of files being written: gouraud.part-1234-a1b2.png


def temporary_name(path) -> Path:
    """A fresh name beside ``path`` with its suffix kept (writers choose the format by it):
    ``room/gouraud.png`` -> ``room/gouraud.part-<pid>-<random>.png``."""
    path = Path(path)
    return path.with_name(f"{path.stem}{PART}{os.getpid()}-{secrets.token_hex(3)}{path.suffix}")


@contextmanager
def replacing(path):
    """``with replacing(path) as part:`` write to ``part``; on leaving the block the file is
    renamed to ``path`` (replacing an earlier one at once), or, if the block raised, removed
    (the earlier file stays as it was)."""
    path = Path(path)
    part = temporary_name(path)
    try:
        yield part
        if not part.exists():
            raise ProsimError(f"nothing was written to {path} (a writer ignored the name "
                              f"{part.name}); report this")
        os.replace(part, path)
    finally:
        part.unlink(missing_ok=True)


def write_text(path, text: str) -> Path:
    """Write ``text`` to ``path`` as :func:`replacing` does; returns the path."""
    with replacing(path) as part:
        part.write_text(text)
    return Path(path)


def refuse_overwrite(path, force: bool, what: str = "", instead: str = "give another name") -> None:
    """A ProsimError when ``path`` exists and ``force`` is not set, naming it and the fix."""
    path = Path(path)
    if path.exists() and not force:
        raise ProsimError(f"{path} exists{f' ({what})' if what else ''}; {instead}, or "
                          "--force (force=True) to overwrite it")


def checksum(path) -> str:
    """The SHA-256 of a file's bytes, in hex."""
    digest = hashlib.sha256()
    with open(path, "rb") as stream:
        for block in iter(lambda: stream.read(1 << 20), b""):
            digest.update(block)
    return digest.hexdigest()


CHECKSUM_ROW = re.compile(r"^\| `(?P<name>[^`]+)` \| (?P<bytes>\d+) \| `(?P<sha>[0-9a-f]{64})` \|$",
                          re.M)


def checksum_table(paths: dict) -> str:
    """A markdown table of the files a run wrote: name, bytes, SHA-256 (``paths``: the name
    each file will have -> where it is now)."""
    rows = [f"| `{name}` | {os.path.getsize(path)} | `{checksum(path)}` |"
            for name, path in paths.items()]
    return "\n".join(["| file | bytes | SHA-256 |", "|---|---|---|", *rows])


def listed_checksum(report, name: str) -> str | None:
    """The SHA-256 that a report (:func:`checksum_table` in it) lists for file ``name``, or
    None where the report lists no such file (or there is no report)."""
    try:
        text = Path(report).read_text()
    except OSError:
        return None
    found = {m["name"]: m["sha"] for m in CHECKSUM_ROW.finditer(text)}
    return found.get(name)


def _alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:        # another user's process: alive
        return True
    return True


class FolderClaim:
    """``with FolderClaim(folder):`` this process alone writes into ``folder`` (created if
    need be). A second claim while the first holds is refused, naming the first's pid; a
    claim whose process is gone (killed) is taken over. On leaving, the lock goes, and so
    does the folder if this claim created it and nothing was left in it."""

    def __init__(self, folder):
        self.folder = Path(folder)
        self.lock = self.folder / LOCK
        self.created = False

    def __enter__(self) -> "FolderClaim":
        if not self.folder.exists():
            self.folder.mkdir(parents=True)
            self.created = True
        elif not self.folder.is_dir():
            raise ProsimError(f"{self.folder} is a file, not a folder; give another --out")
        for _ in range(2):
            try:
                descriptor = os.open(self.lock, os.O_CREAT | os.O_EXCL | os.O_WRONLY)
            except FileExistsError:
                holder = self._holder()
                if self._held(holder):
                    who = f"pid {holder}" if holder is not None else "its pid not yet written"
                    raise ProsimError(f"{self.folder} is being written by another run ({who}); "
                                      "wait for it to finish, or give another --out") from None
                self.lock.unlink(missing_ok=True)   # its writer is gone: the claim is stale
                continue
            with os.fdopen(descriptor, "w") as stream:
                stream.write(str(os.getpid()))
            return self
        raise ProsimError(f"could not claim {self.folder} (its lock {LOCK} keeps coming "
                          "back); remove it if no run is writing there")

    def __exit__(self, *exc) -> None:
        if self._holder() == os.getpid():
            self.lock.unlink(missing_ok=True)
        if self.created and not any(self.folder.iterdir()):
            self.folder.rmdir()

    def _holder(self) -> int | None:
        """The pid in the lock, or None where it holds none (yet)."""
        try:
            return int(self.lock.read_text().strip())
        except (OSError, ValueError):
            return None

    def _held(self, holder: int | None) -> bool:
        """Is the lock held by another live process? A lock with no pid is being written
        (held) unless it is older than a second: then its writer died before writing it."""
        if holder is None:
            try:
                return time.time() - self.lock.stat().st_mtime < 1.0
            except OSError:
                return False
        return holder != os.getpid() and _alive(holder)


FORMAT = 1      # of the .npz files Solution.save and FormFactors.save write (info["format"])


def npz_path(path) -> Path:
    """The name an ``.npz`` is written under: ``path``, with ``.npz`` added unless it ends
    so (as numpy does; a name is checked and printed as it will be)."""
    path = Path(path)
    return path if path.suffix == ".npz" else path.with_name(path.name + ".npz")


def write_npz(path, arrays: dict, info: dict) -> Path:
    """Arrays and a JSON ``info`` (with the FORMAT added) into an ``.npz``, atomically;
    returns the path written (see :func:`npz_path`)."""
    path = npz_path(path)
    with replacing(path) as part, open(part, "wb") as stream:
        np.savez_compressed(stream, **arrays, info=json.dumps({"format": FORMAT, **info}))
    return path


def read_npz(path, what: str) -> tuple[dict, dict]:
    """(arrays, info) of an ``.npz`` that :func:`write_npz` wrote; a FileError naming the
    file for one that is missing, truncated, corrupt, not ours or from a newer PROSIM.
    ``what``: what the file should hold, for messages ("a solution")."""
    path = Path(path)
    try:
        loaded = np.load(path, allow_pickle=False)
        if not isinstance(loaded, np.lib.npyio.NpzFile):
            raise ValueError("a single array (.npy), not an .npz archive")
        with loaded as data:
            arrays = {key: data[key] for key in data.files}
    except FileNotFoundError:
        raise FileError(f"{path} does not exist") from None
    except (OSError, ValueError, EOFError, zipfile.BadZipFile) as exc:
        raise FileError(f"{path} cannot be read as {what} ({type(exc).__name__}: {exc}); it "
                        "may be truncated or not an .npz that PROSIM wrote") from None
    try:
        info = json.loads(str(arrays.pop("info")))
        if not isinstance(info, dict):
            raise ValueError("not a JSON object")
    except (KeyError, ValueError) as exc:
        raise FileError(f"{path} has no readable 'info' record ({exc}); it is not {what} "
                        "that PROSIM wrote") from None
    version = info.get("format", 1)         # files from before the version was written: 1
    if not isinstance(version, int) or version > FORMAT:
        raise FileError(f"{path} is in format {version!r}, newer than this PROSIM reads "
                        f"({FORMAT}); upgrade PROSIM to load it")
    return arrays, info
