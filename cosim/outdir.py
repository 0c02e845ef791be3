"""The output-folder discipline of every command (run, post, sweep, multipass): lock, staging, commit.

One writer per folder. `OutputFolder` takes an exclusive ``fcntl.flock`` on ``<folder>/.cosim.lock``
before anything in the folder is opened for writing; a second command on the same folder fails at
once with one line naming the folder (the first run's files are not touched).  A lock dies with its
process, so a SIGKILLed run leaves no stale lock.

All outputs go to a staging folder ``<folder>/.staging/`` (the ``staging`` attribute).  Only when the
command completed, `OutputFolder.commit` moves them into the folder:

1. the folder's ``manifest.json`` is removed (from here on the folder no longer looks complete),
2. every staged file is renamed into place (``os.replace``: each file is old or new, never half),
3. the files of the previous result set that the new one does not have are deleted (so an old
   ``summary.json`` cannot stay beside a new ``run.h5``),
4. the new manifest (`cosim.files.write_manifest`) is written last, atomically.

A command that fails or is interrupted before the commit leaves the previous complete results and
their manifest untouched and deletes its staging folder; one that dies inside the commit (SIGKILL,
power loss) leaves a folder without a manifest, which the readers refuse (`cosim.files.read_summary`).
A staging folder left by a killed process is removed by the next command that takes the lock.
"""
from __future__ import annotations

import errno
import fcntl
import logging
import os
import shutil
from collections.abc import Iterable, Mapping
from pathlib import Path
from typing import Any

from cosim.errors import CosimError
from cosim.files import MANIFEST, read_manifest, write_manifest

logger = logging.getLogger(__name__)

__all__ = ["OutputFolder", "FolderBusy", "LOCK_FILE", "STAGING"]

LOCK_FILE = ".cosim.lock"
STAGING = ".staging"


class FolderBusy(CosimError):
    """Another cosim process holds the lock on the output folder."""


def _os_error(folder: Path, what: str, e: OSError) -> CosimError:
    reason = os.strerror(e.errno) if e.errno else str(e)
    return CosimError(f"output folder {folder}: cannot {what} ({reason})")


class OutputFolder:
    """An output folder held exclusively by this process, with a staging area (module docstring).

    folder : path  The output folder (created if missing; it must not be a file).
    command : str  What writes it ("run", "post", "sweep", "multipass"), recorded in the manifest.

    Use as ``with OutputFolder(out, "run") as folder: ... write into folder.staging ...;
    folder.commit(manifest)``.  Leaving the block without `commit` discards the staged files.
    """

    def __init__(self, folder: str | Path, command: str):
        self.folder = Path(folder)
        self.command = command
        self.staging = self.folder / STAGING
        self._lock_fd: int | None = None
        self.committed = False

    # -- lock ----------------------------------------------------------------------------------------

    def __enter__(self) -> OutputFolder:
        folder = self.folder
        if folder.exists() and not folder.is_dir():
            raise CosimError(f"output folder {folder} is a file, not a folder; choose another --out")
        try:
            folder.mkdir(parents=True, exist_ok=True)
        except OSError as e:
            raise _os_error(folder, "create it", e) from None
        try:
            fd = os.open(folder / LOCK_FILE, os.O_RDWR | os.O_CREAT, 0o644)
        except OSError as e:
            raise _os_error(folder, "write in it", e) from None
        try:
            fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except OSError as e:
            os.close(fd)
            if e.errno in (errno.EWOULDBLOCK, errno.EAGAIN, errno.EACCES):
                raise FolderBusy(f"output folder {folder} is in use by another cosim process (lock "
                                 f"{folder / LOCK_FILE} held); wait for it or choose another --out") from None
            raise _os_error(folder, "lock it", e) from None
        self._lock_fd = fd
        try:
            os.ftruncate(fd, 0)
            os.write(fd, f"{os.getpid()} {self.command}\n".encode())
            if self.staging.exists():  # left by a killed process: we hold the lock, nobody else uses it
                logger.info("removing stale staging folder %s", self.staging)
                shutil.rmtree(self.staging)
            self.staging.mkdir()
        except OSError as e:
            self._release()
            raise _os_error(folder, "prepare its staging folder", e) from None
        except BaseException:
            self._release()
            raise
        return self

    def _release(self) -> None:
        if self._lock_fd is not None:
            os.close(self._lock_fd)  # closing the descriptor releases the flock
            self._lock_fd = None

    def __exit__(self, exc_type, exc, tb) -> bool:
        try:
            if self.staging.exists():
                shutil.rmtree(self.staging, ignore_errors=True)
        finally:
            self._release()
        return False

    # -- commit --------------------------------------------------------------------------------------

    def staged_files(self) -> list[str]:
        """Relative paths of the files in the staging folder (``.partial`` leftovers excluded)."""
        return sorted(str(p.relative_to(self.staging)) for p in self.staging.rglob("*")
                      if p.is_file() and not p.name.endswith(".partial"))

    def commit(self, manifest: Mapping[str, Any], keep: Iterable[str] = ()) -> Path:
        """Move the staged files into the folder and write its manifest (module docstring, steps 1-4).

        manifest : dict  Fields of the new manifest (`cosim.files.write_manifest` adds ``files``,
            ``command`` and the time).
        keep : relative paths of files already in the folder that belong to the new result set
            (``run.h5`` when ``cosim post`` writes beside its log).
        Returns the manifest path.
        """
        if self._lock_fd is None:
            raise CosimError(f"output folder {self.folder}: commit outside the `with` block")
        folder = self.folder
        new = self.staged_files()
        kept = [k for k in keep if (folder / k).is_file()]
        old = read_manifest(folder)
        previous = list(old.get("files", [])) if old else []
        try:
            (folder / MANIFEST).unlink(missing_ok=True)
            for rel in new:
                target = folder / rel
                target.parent.mkdir(parents=True, exist_ok=True)
                os.replace(self.staging / rel, target)
            for rel in previous:
                if rel not in new and rel not in kept and rel != MANIFEST:
                    (folder / rel).unlink(missing_ok=True)
            path = write_manifest(folder, {**manifest, "command": self.command}, sorted({*new, *kept}))
            _fsync_dir(folder)
        except OSError as e:
            raise _os_error(folder, "move the finished results into place", e) from None
        self.committed = True
        return path


def _fsync_dir(folder: Path) -> None:
    """Flush the folder's directory entries (the renames) to disk."""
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
