"""The lock of a run folder: one process at a time writes it.

An advisory lock (flock) on <folder>/lock: the kernel drops it when its process ends,
however it ends (kill -9, a LAMMPS ERROR), so the lock of a dead run never blocks the resume.
"""

import fcntl
import os
import socket
import time
from pathlib import Path

LOCK = "lock"

_held = {}  # folder -> open lock file of this process (the lock lives as long as it is open)


class FolderInUse(RuntimeError):
    """Another live process holds the lock of an output folder."""


class LockWriteError(OSError):
    """The lock file of an output folder cannot be written (a full disk, a quota)."""


def acquire_lock(folder):
    """Make this process the only writer of folder, or raise FolderInUse.

    The file names the holder for the error message of the next process that tries.
    Raises FolderInUse naming the folder, the holder's pid and host.
    """
    path = Path(folder) / LOCK
    handle = open(path, "a+")
    try:
        fcntl.flock(handle, fcntl.LOCK_EX | fcntl.LOCK_NB)
    except BlockingIOError:
        handle.seek(0)
        holder = handle.read().strip() or "a process that has not yet written its name"
        handle.close()
        raise FolderInUse(f"output folder {folder} is in use by {holder} (lock file {path}); "
                          "wait for that run to end or choose another output folder (out)") from None
    try:
        handle.truncate(0)
        handle.write(f"pid {os.getpid()} on host {socket.gethostname()} since "
                     f"{time.strftime('%Y-%m-%dT%H:%M:%S%z')}\n")
        handle.flush()
    except OSError as error:  # a full disk: name the folder, not only the errno
        try:
            handle.close()  # (which flushes what could not be written, and fails again)
        except OSError:
            pass
        raise LockWriteError(f"cannot write the lock file {path} of output folder {folder}: "
                             f"{error.strerror} (errno {error.errno}); free space there or "
                             "choose another output folder (out)") from None
    _held[str(folder)] = handle


def release_lock(folder):
    """Give up this process's lock of folder (the file stays, emptied: nobody holds it)."""
    handle = _held.pop(str(folder), None)
    if handle is not None:
        handle.truncate(0)
        handle.close()  # closing the file releases the flock
