"""A one-node Slurm cluster on this machine, for the tests of `lucy-kappa sweep --slurm`.

Debian's slurm-wlm and munge, run as root from a private folder: its own munge key and
socket, its own slurm.conf (this host as controller and as the one node, ports free at the
start), state and logs, so that it touches no Slurm or munge that may run here already.  The
three daemons run in the foreground as children of the test and are stopped by their PIDs.
"""

import os
import shutil
import socket
import subprocess
import time
from contextlib import contextmanager
from pathlib import Path

COMMANDS = ("munged", "slurmctld", "slurmd", "sbatch", "squeue", "scontrol", "sinfo")

SLURM_CONF = """\
ClusterName=lucykappa
SlurmctldHost={host}
SlurmctldPort={ctld_port}
SlurmdPort={slurmd_port}
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
CredType=cred/munge
AuthInfo=socket={folder}/munge.socket
StateSaveLocation={folder}/state
SlurmdSpoolDir={folder}/spool
SlurmctldPidFile={folder}/slurmctld.pid
SlurmdPidFile={folder}/slurmd.pid
SlurmctldLogFile={folder}/slurmctld.log
SlurmdLogFile={folder}/slurmd.log
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
SelectType=select/cons_tres
SelectTypeParameters=CR_Core
SchedulerType=sched/builtin
ReturnToService=2
MpiDefault=none
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
NodeName={host} CPUs={cpus} State=UNKNOWN
PartitionName=lucykappa Nodes=ALL Default=YES MaxTime=INFINITE State=UP
"""


def why_not_here():
    """Why no cluster can be started on this machine, or None."""
    missing = [command for command in COMMANDS if shutil.which(command) is None]
    if missing:
        return f"no {', '.join(missing)} here (apt-get install slurm-wlm munge)"
    if os.geteuid() != 0:
        return "slurmctld and slurmd of a one-node test cluster need root"
    return None


def free_ports(count):
    """`count` TCP ports nobody listens on now."""
    sockets = [socket.socket() for _ in range(count)]
    try:
        for s in sockets:
            s.bind(("", 0))
        return [s.getsockname()[1] for s in sockets]
    finally:
        for s in sockets:
            s.close()


def daemon(command, folder, name):
    """Start a daemon in the foreground, its output in <folder>/<name>.out."""
    with open(folder / f"{name}.out", "w") as output:
        return subprocess.Popen(command, stdout=output, stderr=subprocess.STDOUT,
                                stdin=subprocess.DEVNULL)


def wait_until_idle(env, daemons, timeout=60.0):
    """Wait until the node reports idle; raises RuntimeError if it does not, or a daemon ends."""
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        ended = [p.args[0] for p in daemons if p.poll() is not None]
        if ended:
            raise RuntimeError(f"{', '.join(ended)} of the test cluster ended at start-up")
        state = subprocess.run(["sinfo", "-h", "-o", "%T"], env=env, capture_output=True,
                               text=True).stdout.strip()
        if state == "idle":
            return
        time.sleep(0.5)
    raise RuntimeError(f"the test cluster's node is not idle after {timeout:.0f} s")


@contextmanager
def one_node_cluster(folder):
    """Run munged, slurmctld and slurmd from folder; yields the environment (SLURM_CONF)
    in which Slurm's commands talk to this cluster."""
    folder = Path(folder)
    for sub in ("state", "spool"):
        (folder / sub).mkdir(parents=True, exist_ok=True)
    key = folder / "munge.key"
    key.write_bytes(os.urandom(1024))
    key.chmod(0o600)
    ctld_port, slurmd_port = free_ports(2)
    conf = folder / "slurm.conf"
    conf.write_text(SLURM_CONF.format(host=socket.gethostname().split(".")[0], folder=folder,
                                      ctld_port=ctld_port, slurmd_port=slurmd_port,
                                      cpus=os.cpu_count()))
    env = dict(os.environ, SLURM_CONF=str(conf))
    daemons = []
    try:
        daemons.append(daemon(["munged", "--foreground", "--force", f"--key-file={key}",
                               f"--socket={folder}/munge.socket",
                               f"--log-file={folder}/munged.log",
                               f"--pid-file={folder}/munged.pid",
                               f"--seed-file={folder}/munged.seed"], folder, "munged"))
        for name in ("slurmctld", "slurmd"):
            daemons.append(daemon([name, "-D", "-f", str(conf)], folder, name))
        wait_until_idle(env, daemons)
        yield env
    finally:
        for process in reversed(daemons):
            process.terminate()
            try:
                process.wait(timeout=20)
            except subprocess.TimeoutExpired:
                process.kill()
                process.wait()
