"""Independent tasks on Ray: a Ray instance started on this machine, or an existing cluster by address.

`connect` starts or joins Ray; `run_tasks` runs one function over many argument tuples, each task reserving
`cpus` CPU cores, and yields the results as they finish. Nothing here knows what a task computes; the
callers (`pipeline/runs/ablate_grid.py`, `pipeline/runs/student_sweep.py`) keep results a function of their
arguments only, wherever a task lands.
"""

import os
import platform
import shutil
import socket
import tempfile
from collections.abc import Callable, Iterable, Iterator
from contextlib import contextmanager
from dataclasses import dataclass
from pathlib import Path

from pipeline.errors import PipelineError

ADDRESS_VARIABLE = "RAY_ADDRESS"
"""The environment variable that names a cluster to join when no `--address` is given (Ray's own)."""
LOCAL_HOST = "127.0.0.1"
"""A Ray instance started here binds to loopback only."""
CLUSTER_MODE_VARIABLE = "RAY_ENABLE_WINDOWS_OR_OSX_CLUSTER"
"""Ray's switch for multi-node mode. When it is on (Linux's default), Ray turns a node address of 127.0.0.1
into the machine's network address, and its servers then listen on every interface. Off, the node is
127.0.0.1 and every Ray server listens there only. Ray reads it once, when it is first imported."""


class ClusterError(PipelineError, RuntimeError):
    """Ray could not be started or joined, or no node can run a task of the requested size."""


@dataclass(frozen=True)
class Cluster:
    address: str | None
    """The cluster joined, or None for the Ray instance started on this machine."""
    total_cpus: int
    largest_node_cpus: int
    nodes: int

    def describe(self) -> str:
        where = f"the Ray cluster at {self.address}" if self.address else "a Ray instance on this machine"
        return f"{where}: {self.nodes} node(s), {self.total_cpus} CPU(s)"


def cluster_address(address: str | None) -> str | None:
    """`address`, else `$RAY_ADDRESS`, else None (start Ray here)."""
    return address or os.environ.get(ADDRESS_VARIABLE) or None


@contextmanager
def connect(address: str | None, local_cpus: int | None, task_cpus: int,
            task_cpus_key: str = "ablate.cpus_per_variant") -> Iterator[Cluster]:
    """Join the cluster at `address` (or `$RAY_ADDRESS`), or start Ray on this machine with `local_cpus`
    cores (None: all of them), no dashboard, on 127.0.0.1; shut the connection (and a local instance) down
    on exit. Refuses a cluster where no node has `task_cpus` cores (the setting `task_cpus_key`): its tasks
    would wait forever."""
    import ray

    address = cluster_address(address)
    if address is None:
        cpus = local_cpus or os.cpu_count() or 1
        if cpus < task_cpus:
            raise ClusterError(f"the Ray instance started here would have {cpus} CPU core(s) (ablate.local_cpus, "
                               f"default all of this machine's), fewer than the {task_cpus} one task reserves "
                               f"({task_cpus_key})")
        options = dict(address="local", num_cpus=cpus, include_dashboard=False, _node_ip_address=LOCAL_HOST)
    else:
        options = dict(address=address)
    try:
        with _loopback_node(address is None):
            ray.init(**options, log_to_driver=True, configure_logging=False, runtime_env=_worker_environment())
    except (ConnectionError, RuntimeError, ValueError) as error:
        raise ClusterError(f"could not {'join the Ray cluster at ' + address if address else 'start Ray'}: "
                           f"{error}") from None
    try:
        nodes = [node for node in ray.nodes() if node.get("Alive")]
        per_node = [int(node.get("Resources", {}).get("CPU", 0)) for node in nodes]
        cluster = Cluster(address, sum(per_node), max(per_node, default=0), len(nodes))
        if cluster.largest_node_cpus < task_cpus:
            raise ClusterError(f"{cluster.describe()}; no node has the {task_cpus} CPU core(s) one task reserves "
                               f"(lower {task_cpus_key} or add a larger node)")
        yield cluster
    finally:
        ray.shutdown()


@contextmanager
def _loopback_node(local: bool) -> Iterator[None]:
    """While Ray starts an instance here (`local`), its multi-node mode is off (`CLUSTER_MODE_VARIABLE`), so
    that the node is 127.0.0.1 and every server it starts listens there only; the setting is restored
    afterwards. A cluster joined by address is joined as Ray does by default. Ray 2.61 reads the mode into
    `ray_constants` at import, which is why the module attribute is set too (it is read when the node's
    address is resolved)."""
    if not local:
        yield
        return
    from ray._private import ray_constants

    saved = os.environ.get(CLUSTER_MODE_VARIABLE), ray_constants.ENABLE_RAY_CLUSTER
    os.environ[CLUSTER_MODE_VARIABLE], ray_constants.ENABLE_RAY_CLUSTER = "0", False
    try:
        yield
    finally:
        if saved[0] is None:
            os.environ.pop(CLUSTER_MODE_VARIABLE, None)
        else:
            os.environ[CLUSTER_MODE_VARIABLE] = saved[0]
        ray_constants.ENABLE_RAY_CLUSTER = saved[1]


def _worker_environment() -> dict:
    """Workers import the same code as the driver: its `PYTHONPATH`, when set (a checkout that is not the
    installed package)."""
    path = os.environ.get("PYTHONPATH")
    return {"env_vars": {"PYTHONPATH": path}} if path else {}


def run_tasks(function: Callable, arguments: Iterable[tuple], cpus: int) -> Iterator[tuple[int, object]]:
    """`function(*args)` for every tuple in `arguments` as Ray tasks of `cpus` cores each; yields (index,
    result) in the order they finish. A task's exception is raised here (the others are cancelled)."""
    import ray

    remote = ray.remote(num_cpus=cpus, max_retries=0)(function)
    pending = {remote.remote(*args): index for index, args in enumerate(arguments)}
    try:
        while pending:
            done, _ = ray.wait(list(pending), num_returns=1)
            index = pending.pop(done[0])
            try:
                yield index, ray.get(done[0])
            except ray.exceptions.RayTaskError as error:
                cause = error.cause if isinstance(error.cause, BaseException) else error
                raise cause from None
    finally:
        for reference in pending:
            ray.cancel(reference, force=True)


def put(value: object):
    """`value` in Ray's object store, shipped once to every node that needs it."""
    import ray

    return ray.put(value)


def node_description() -> dict[str, str | None]:
    """Where the calling task runs: host name, CPU model and Ray node id (for timing files only; None when
    called outside Ray, which asking Ray for it would start)."""
    import ray

    node = ray.get_runtime_context().get_node_id() if ray.is_initialized() else None
    return {"host": socket.gethostname(), "cpu": cpu_model(), "ray_node_id": node}


def cpu_model() -> str:
    """The CPU's model name (Linux: /proc/cpuinfo), else what `platform` knows."""
    try:
        with open("/proc/cpuinfo") as handle:
            for line in handle:
                if line.startswith("model name"):
                    return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or platform.machine() or "unknown"


def pack_folder(folder: Path) -> dict[str, bytes]:
    """Every file under `folder` by its relative path: how inputs and results travel between the driver and
    a task on another node (no shared file system needed)."""
    folder = Path(folder)
    return {path.relative_to(folder).as_posix(): path.read_bytes() for path in sorted(folder.rglob("*"))
            if path.is_file()}


def unpack_folder(files: dict[str, bytes], folder: Path) -> Path:
    """Write what `pack_folder` read into `folder`; returns `folder`."""
    folder = Path(folder)
    for relative, content in files.items():
        (folder / relative).parent.mkdir(parents=True, exist_ok=True)
        (folder / relative).write_bytes(content)
    return folder


def publish_folder(folder: Path, files: dict[str, bytes]) -> None:
    """Replace `folder` by `files`, written into a hidden folder beside it and renamed into place, so a killed
    driver leaves the old folder or the new one, never a mix (a leftover `.<name>.*` folder is garbage)."""
    folder = Path(folder)
    folder.parent.mkdir(parents=True, exist_ok=True)
    staging = Path(tempfile.mkdtemp(dir=folder.parent, prefix=f".{folder.name}."))
    try:
        unpack_folder(files, staging)
        shutil.rmtree(folder, ignore_errors=True)
        staging.rename(folder)
    finally:
        shutil.rmtree(staging, ignore_errors=True)
