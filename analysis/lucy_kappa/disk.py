"""The disk under a run folder: why a write fails, and the room a running deck keeps.

LAMMPS does not report why its writes failed, so the cause is asked of the file system
directly, with a write of the size that must fit (write_error, room_for_restart); while a
segment runs, the reserve file holds the space its last restart file needs (deck.py).
"""

import errno
import grp
import os
import pwd
from pathlib import Path

PROBE_BYTES = 1 << 16


def write_error(folder, size=PROBE_BYTES):
    """Why a write of size bytes into folder fails now, as 'No space left on device
    (ENOSPC)', or None.

    A probe file of size bytes, removed again.  It sees what statvfs does not: a
    user's or group's quota (EDQUOT, named by quota_text).
    """
    probe = Path(folder) / ".write-probe"
    try:
        with open(probe, "wb") as handle:
            handle.write(b"\0" * size)
            handle.flush()
            os.fsync(handle.fileno())
    except OSError as error:
        return os_error_text(error) + (quota_text(folder) if error.errno == errno.EDQUOT else "")
    finally:
        try:
            probe.unlink()
        except OSError:
            pass
    return None


def quota_text(folder):
    """Which quota a write into folder runs into, as ': the disk quota of user NAME (uid N)
    or group ... on the file system mounted at M (quota -s shows it)'."""
    mount = Path(folder).resolve()
    while not os.path.ismount(mount):
        mount = mount.parent
    uid, gid = os.geteuid(), os.getegid()
    try:
        user = pwd.getpwuid(uid).pw_name
    except KeyError:
        user = str(uid)
    try:
        group = grp.getgrgid(gid).gr_name
    except KeyError:
        group = str(gid)
    return (f": the disk quota of user {user} (uid {uid}) or group {group} (gid {gid}) on "
            f"the file system mounted at {mount} (quota -s shows it)")


def os_error_text(error):
    """An OSError's cause as 'No space left on device (ENOSPC)'."""
    name = errno.errorcode.get(error.errno, str(error.errno))
    return f"{error.strerror or error} ({name})"


# space kept free in the output folder while a segment runs, given back when a write fails so
# that the restart file LAMMPS writes at that step (and its log) still fit: LAMMPS stops at a
# failed restart write by itself, with a message that names neither the file nor the cause
RESERVE = "reserve"
RESERVE_BYTES_PER_ATOM = 256  # a restart file of the decks' atom style holds ~100 per atom
RESERVE_BYTES_MIN = 1 << 16


def make_reserve(folder, natoms):
    """Write the reserve file (RESERVE_BYTES_PER_ATOM per atom); why that failed, or None."""
    folder = Path(folder)
    try:
        with open(folder / RESERVE, "wb") as handle:
            handle.write(b"\0" * max(RESERVE_BYTES_MIN, RESERVE_BYTES_PER_ATOM * natoms))
            handle.flush()
            os.fsync(handle.fileno())
    except OSError:
        return f"a write failed: {folder / RESERVE} (space kept for a failed write)"
    return None


def restart_bytes(folder):
    """Size of the newest restart file of folder (bytes; 0 if there is none): what the next
    one needs, as it holds the same atoms."""
    from .segments import segment_files
    restarts = segment_files(folder, "restart")
    return restarts[-1][1].stat().st_size if restarts else 0


def room_for_restart(folder, start, step):
    """Why the restart file that LAMMPS writes at step into folder, where the segment that
    writes it started at step start, would not fit, or None.

    It needs as many bytes as the newest restart file of the folder (the same
    atoms): first the free space that statvfs reports, then a probe write of that
    size, which a quota refuses where statvfs sees room (the reserve file is held
    meanwhile, so that the write fits once the reserve is given back).
    """
    folder = Path(folder)
    need = restart_bytes(folder)
    if step <= start or not need:
        return None
    path = folder / f"restart.{step}"
    disk = os.statvfs(folder)
    free = disk.f_bavail * disk.f_frsize
    if free < need:
        return f"a write would fail at step {step}: {path} needs {need} bytes, {free} are free"
    if write_error(folder, need) is None:
        return None
    return (f"a write would fail at step {step}: {path} needs {need} bytes, which the file "
            f"system refuses though {free} are free")
