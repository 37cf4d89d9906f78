"""One run per results folder: an OS lock (``fcntl.flock``) on ``<folder>/.lock``.

The lock belongs to the open file, so it ends with the process however that ends (SIGKILL
included): a killed run never leaves a stale lock, and the file itself may stay. The file
holds the holder's pid, for the refusal's message. The file is opened close-on-exec, so the
workers a run spawns never hold it. Where flock is missing (not POSIX), nothing is locked.
"""

from __future__ import annotations

import contextlib
import os
from pathlib import Path

from waiter_cli.errors import UserError

LOCK_NAME = ".lock"


def _holder_pid(fd: int, wait_s: float = 1.0) -> str:
    """The pid the holder wrote, waiting briefly: it writes it just after taking the lock."""
    import time

    deadline = time.monotonic() + wait_s
    while True:
        holder = os.pread(fd, 32, 0).decode(errors="replace").strip()
        if holder.isdigit() or time.monotonic() > deadline:
            return holder
        time.sleep(0.02)


class FolderLock:
    """Hold ``folder``'s lock from :meth:`acquire` until :meth:`release` (or process exit)."""

    def __init__(self, folder: Path):
        self.folder = Path(folder)
        self.fd: int | None = None

    def acquire(self) -> FolderLock:
        """Take the lock, or raise a UserError naming the folder and the live holder's pid."""
        try:
            import fcntl
        except ImportError:  # not POSIX: no lock
            return self
        self.folder.mkdir(parents=True, exist_ok=True)
        fd = os.open(self.folder / LOCK_NAME, os.O_RDWR | os.O_CREAT, 0o644)
        try:
            fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except OSError:  # held by another live process
            holder = _holder_pid(fd)
            os.close(fd)
            who = f"another waiter run (pid {holder})" if holder.isdigit() else "another waiter run"
            raise UserError(f"{self.folder}: {who} is writing here; wait for it or choose another --out") from None
        os.ftruncate(fd, 0)
        os.pwrite(fd, f"{os.getpid()}\n".encode(), 0)
        self.fd = fd
        return self

    def release(self) -> None:
        fd, self.fd = self.fd, None
        if fd is not None:
            with contextlib.suppress(OSError):
                os.ftruncate(fd, 0)
            os.close(fd)  # closing the file ends the lock

    def __enter__(self) -> FolderLock:
        return self.acquire()

    def __exit__(self, *exc) -> None:
        self.release()
