"""The ablation grid on Ray: grid and config records, skipping finished variants, placement settings, and a
real two-node Ray cluster over loopback whose results equal a local run's byte for byte."""

import ipaddress
import json
import os
import shutil
import signal
import socket
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np
import psutil
import pytest

from pipeline.cluster import CLUSTER_MODE_VARIABLE, ClusterError, connect
from pipeline.machine import NUMERIC_KEYS, describe
from pipeline.params import ParamsError, validate_params
from pipeline.runs.ablate_grid import GridOutputs, plan, run
from pipeline.runs.terrain import TerrainOutputs
from pipeline.runs.terrain import run as build_terrains
from pipeline.teacher.variants import CONFIG_FILE, GRID_FILE, SUMMARY_FILE, variant_config, variant_grid
from tests.conftest import TINY_PARAMS

pytestmark = pytest.mark.xdist_group("ablate_grid")  # one worker: the module's local run is built once

RAY = Path(sys.executable).parent / "ray"
TINY = validate_params({**TINY_PARAMS, "ablate": {**TINY_PARAMS["ablate"], "local_cpus": 2}})
VARIANTS = ["fixed-ent0.0-seed0", "fixed-ent0.01-seed0", "adaptive-ent0.0-seed0", "adaptive-ent0.01-seed0"]
RESULT_FILES = ("metrics.json", "training.csv", "config.json", "model/model.zip", "model/vecnormalize.pkl",
                "model/manifest.json")


def _with(params, **ablate):
    raw = params.model_dump(mode="json")
    raw["ablate"].update(ablate)
    return validate_params(raw)


def _outputs(root: Path) -> GridOutputs:
    return GridOutputs(root / "ablate", root / "checkpoints", root / "timing")


def _results(out: Path) -> dict[str, bytes]:
    return {f"{variant}/{name}": (out / variant / name).read_bytes() for variant in VARIANTS for name in RESULT_FILES}


@pytest.fixture(scope="module")
def tiny_terrain(tmp_path_factory) -> Path:
    folder = tmp_path_factory.mktemp("terrain")
    build_terrains(TINY.terrain, TerrainOutputs(folder / "data", folder / "previews", folder / "t.rrd"))
    return folder / "data"


@pytest.fixture(scope="module")
def local_run(tiny_terrain: Path, tmp_path_factory) -> tuple[Path, dict]:
    """The tiny 2 x 2 x 1 grid on a Ray instance started here (2 CPUs, one per variant)."""
    root = tmp_path_factory.mktemp("local")
    return root, run(TINY, tiny_terrain, _outputs(root), address=None)


# --- grid and config records (no Ray) ----------------------------------------------------------------------

def test_the_grid_is_schedules_by_ent_coefs_by_seeds():
    params = _with(TINY, seeds=[0, 1])
    assert variant_grid(params) == [(s, c, seed) for s in ("fixed", "adaptive") for c in (0.0, 0.01) for seed in (0, 1)]


def test_the_config_record_holds_what_the_variant_computes_and_not_where_it_runs():
    record = variant_config(TINY, "fixed", 0.0, 0, {"train": {}}, "code")
    assert record["params"]["teacher"]["ppo"]["schedule"] == "fixed" and record["params"]["teacher"]["seed"] == 0
    assert record["params"]["env"]["num_threads"] == TINY.ablate.cpus_per_variant
    assert record == variant_config(_with(TINY, local_cpus=7), "fixed", 0.0, 0, {"train": {}}, "code")
    assert record != variant_config(_with(TINY, eval_episodes=3), "fixed", 0.0, 0, {"train": {}}, "code")
    assert record != variant_config(_with(TINY, perturbation={"friction": 0.2}), "fixed", 0.0, 0, {"train": {}}, "code")
    assert record != variant_config(_with(TINY, reward_weights={"forward_velocity": 2.0}), "fixed", 0.0, 0,
                                    {"train": {}}, "code")
    assert record != variant_config(TINY, "fixed", 0.0, 0, {"train": {}}, "other code")
    assert record != variant_config(TINY, "fixed", 0.0, 0, {"train": {"x": 1}}, "code")


def test_plan_keeps_a_folder_only_with_the_same_record_and_a_summary(tmp_path: Path):
    terrain, code = {"train": {}}, "code"
    for (schedule, ent_coef, seed), finished in zip(variant_grid(TINY), (True, False, True, False), strict=True):
        folder = tmp_path / f"{schedule}-ent{ent_coef}-seed{seed}"
        folder.mkdir()
        record = variant_config(TINY if finished else _with(TINY, eval_episodes=5), schedule, ent_coef, seed, terrain,
                                code)
        (folder / CONFIG_FILE).write_text(json.dumps(record))
        (folder / SUMMARY_FILE).write_text("{}")
    (tmp_path / VARIANTS[2] / SUMMARY_FILE).unlink()  # killed before its summary: not finished
    planned = plan(TINY, tmp_path, terrain, code)
    assert [(p.name, p.finished) for p in planned] == [(VARIANTS[0], True), (VARIANTS[1], False),
                                                       (VARIANTS[2], False), (VARIANTS[3], False)]


# --- bad settings ------------------------------------------------------------------------------------------

@pytest.mark.parametrize(("ablate", "message"), [
    ({"cpus_per_variant": 0}, r"ablate\.cpus_per_variant: Input should be greater than or equal to 1 \(got 0\)"),
    ({"local_cpus": 0}, r"ablate\.local_cpus: Input should be greater than or equal to 1"),
    ({"cpus_per_variant": 4, "local_cpus": 2},
     r"ablate\.local_cpus \(2\) is less than ablate\.cpus_per_variant \(4\): no variant would fit"),
    ({"cpus_per_variant": "two"}, r"ablate\.cpus_per_variant: Input should be a valid integer"),
])
def test_bad_placement_settings_name_the_key(ablate: dict, message: str):
    with pytest.raises(ParamsError, match=message):
        validate_params({"ablate": ablate})


def test_a_variant_larger_than_this_machine_is_refused_before_ray_starts():
    with pytest.raises(ClusterError, match=r"would have 1 CPU core\(s\) \(ablate\.local_cpus, default all of this "
                                           r"machine's\), fewer than the 2 one task reserves \(ablate\.cpus_per_variant\)"):
        with connect(None, 1, 2):
            pass


def _listening(processes: list[psutil.Process]) -> set[str]:
    """The addresses on which `processes` accept TCP connections (an IPv4 address mapped into IPv6, as
    gRPC reports it, as the IPv4 address)."""
    found = set()
    for process in processes:
        try:
            connections = process.net_connections(kind="tcp")
        except (psutil.NoSuchProcess, psutil.AccessDenied):
            continue
        for connection in connections:
            if connection.status == psutil.CONN_LISTEN:
                host = ipaddress.ip_address(connection.laddr.ip.split("%")[0])
                found.add(str(getattr(host, "ipv4_mapped", None) or host))
    return found


def test_a_ray_instance_started_here_listens_on_loopback_only():
    import ray

    with connect(None, 1, 1):
        nodes = [node["NodeManagerAddress"] for node in ray.nodes()]
        here = psutil.Process()
        addresses = _listening([here, *here.children(recursive=True)])
    assert nodes == ["127.0.0.1"]
    assert addresses == {"127.0.0.1"}, f"Ray's servers listen on {sorted(addresses)}"
    assert CLUSTER_MODE_VARIABLE not in os.environ  # restored after the start


# --- a local run, then nothing or only the new variants ----------------------------------------------------

def test_a_local_run_trains_every_variant_and_records_where(local_run):
    root, result = local_run
    assert sorted(result["trained"]) == sorted(VARIANTS) and result["skipped"] == []
    grid = json.loads((root / "ablate" / GRID_FILE).read_text())
    assert [entry["variant"] for entry in grid["variants"]] == VARIANTS
    for variant in VARIANTS:
        timing = json.loads((root / "timing" / f"{variant}.json").read_text())
        assert {"wall_time_s", "host", "cpu", "ray_node_id", "cpus"} <= set(timing)
        assert timing["host"] == socket.gethostname() and timing["cpus"] == 1
        assert "host" not in (root / "ablate" / variant / SUMMARY_FILE).read_text()
        summary = json.loads((root / "ablate" / variant / SUMMARY_FILE).read_text())
        perturbed = summary["perturbed"]  # every variant also evaluated under pushes and low friction
        assert {kind: list(levels) for kind, levels in perturbed.items()} == {
            "pushes": ["steep_slopes", "hills_rough"], "low_friction": ["steep_slopes", "hills_rough"]}
        assert perturbed["pushes"]["hills_rough"]["episodes"] == TINY.ablate.eval_episodes
        assert summary["pushes_success"] == np.mean([perturbed["pushes"][level]["success_rate"]
                                                     for level in ("steep_slopes", "hills_rough")])
        assert 0.0 <= summary["low_friction_success"] <= 1.0


def test_a_finished_variant_is_not_rerun_and_a_new_seed_trains_alone(local_run, tiny_terrain: Path, tmp_path: Path):
    source, _ = local_run
    shutil.copytree(source, tmp_path / "copy")  # keep the module's run as it is for the two-node comparison
    root = tmp_path / "copy"
    before = _results(root / "ablate")
    stamps = {variant: (root / "ablate" / variant / SUMMARY_FILE).stat().st_mtime_ns for variant in VARIANTS}
    again = run(_with(TINY, local_cpus=1), tiny_terrain, _outputs(root))  # placement changed: still finished
    assert again == {"trained": [], "skipped": VARIANTS}
    assert _results(root / "ablate") == before
    assert stamps == {variant: (root / "ablate" / variant / SUMMARY_FILE).stat().st_mtime_ns for variant in VARIANTS}
    more = run(_with(TINY, schedules=["fixed"], seeds=[0, 1]), tiny_terrain, _outputs(root))
    assert more == {"trained": ["fixed-ent0.0-seed1", "fixed-ent0.01-seed1"],
                    "skipped": ["fixed-ent0.0-seed0", "fixed-ent0.01-seed0"]}
    grid = json.loads((root / "ablate" / GRID_FILE).read_text())
    current = ["fixed-ent0.0-seed0", "fixed-ent0.0-seed1", "fixed-ent0.01-seed0", "fixed-ent0.01-seed1"]
    assert [entry["variant"] for entry in grid["variants"]] == current
    assert sorted(p.name for p in (root / "ablate").iterdir()) == sorted([*current, GRID_FILE])  # only the grid
    assert sorted(p.stem for p in (root / "timing").iterdir()) == sorted(current)
    assert (root / "checkpoints" / "_out_of_grid" / "adaptive-ent0.0-seed0" / SUMMARY_FILE).is_file()
    back = run(_with(TINY, seeds=[0, 1]), tiny_terrain, _outputs(root))  # the adaptive seed-0 ones come back
    assert back == {"trained": ["adaptive-ent0.0-seed1", "adaptive-ent0.01-seed1"],
                    "skipped": [*current, "adaptive-ent0.0-seed0", "adaptive-ent0.01-seed0"]}
    assert _results(root / "ablate") == before


def test_the_simulation_thread_count_does_not_change_a_result(local_run, tiny_terrain: Path, tmp_path: Path):
    """`cpus_per_variant` sets the variant's simulation threads; two threads give the same training log,
    summary and model as one (only the manifest differs: its config hash includes the count)."""
    source, _ = local_run
    run(_with(TINY, cpus_per_variant=2, schedules=["adaptive"], ent_coefs=[0.01]), tiny_terrain, _outputs(tmp_path))
    for name in ("training.csv", "metrics.json", "model/model.zip", "model/vecnormalize.pkl"):
        assert (tmp_path / "ablate" / VARIANTS[3] / name).read_bytes() == (source / "ablate" / VARIANTS[3] / name).read_bytes()


# --- a real two-node cluster over loopback -----------------------------------------------------------------

def _free_port() -> int:
    with socket.socket() as probe:
        probe.bind(("127.0.0.1", 0))
        return probe.getsockname()[1]


WORKER_NODE = (
    "import sys\n"
    "from ray._private import services\n"
    "from ray.scripts.scripts import main\n"
    "services.resolve_ip_for_localhost = lambda host: host\n"
    "sys.argv[0] = 'ray'\n"
    "sys.exit(main())\n"
)
"""`ray start` for a worker node that stays on 127.0.0.1. Ray 2.61 turns 127.0.0.1 into the machine's network
address (and then listens on every interface) unless its multi-node mode is off, and with it off it refuses to
start a worker node; so the worker keeps the address as given, and the head runs with the mode off."""


def _start_node(args: list[str], temp_dir: str, head: bool) -> subprocess.Popen:
    """`ray start --block ...` in its own process group, so that teardown stops exactly these processes (`ray
    stop --force` would stop every Ray instance on the machine, other users' too); every node on loopback."""
    command = [str(RAY)] if head else [sys.executable, "-c", WORKER_NODE]
    return subprocess.Popen(
        [*command, "start", "--block", "--num-cpus=1", "--disable-usage-stats", f"--temp-dir={temp_dir}",
         f"--dashboard-agent-listen-port={_free_port()}", f"--metrics-export-port={_free_port()}", *args],
        stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, start_new_session=True,
        env={**os.environ, "RAY_USAGE_STATS_ENABLED": "0", **({CLUSTER_MODE_VARIABLE: "0"} if head else {})},
    )


def _group(node: subprocess.Popen) -> list[psutil.Process]:
    """The processes of `node`'s process group."""
    found = []
    for process in psutil.process_iter():
        try:
            if os.getpgid(process.pid) == node.pid:
                found.append(process)
        except (ProcessLookupError, psutil.NoSuchProcess):
            continue
    return found


def _stop(node: subprocess.Popen) -> None:
    for sig in (signal.SIGTERM, signal.SIGKILL):
        try:
            os.killpg(node.pid, sig)
        except ProcessLookupError:
            return
        try:
            node.wait(timeout=15)
            time.sleep(1)
        except subprocess.TimeoutExpired:
            continue
    try:
        os.killpg(node.pid, signal.SIGKILL)  # any child left in the group
    except ProcessLookupError:
        pass


def _wait_for_nodes(address: str, count: int, timeout_s: float = 90.0) -> None:
    code = ("import ray, sys; ray.init(address=sys.argv[1], configure_logging=False, log_to_driver=False); "
            "print(sum(1 for n in ray.nodes() if n['Alive']))")
    deadline = time.monotonic() + timeout_s
    while time.monotonic() < deadline:
        probe = subprocess.run([sys.executable, "-c", code, address], capture_output=True, text=True, timeout=60,
                               env={**os.environ, CLUSTER_MODE_VARIABLE: "0"})
        if probe.returncode == 0 and probe.stdout.strip().splitlines()[-1:] == [str(count)]:
            return
        time.sleep(2)
    raise AssertionError(f"the Ray cluster at {address} did not reach {count} nodes")


def test_two_nodes_over_loopback_give_the_local_results(local_run, tiny_terrain: Path, tmp_path: Path, monkeypatch):
    from ray._private import ray_constants

    monkeypatch.setattr(ray_constants, "ENABLE_RAY_CLUSTER", False)  # this driver, too, keeps 127.0.0.1
    port = _free_port()
    address = f"127.0.0.1:{port}"
    temp_dir = tempfile.mkdtemp(prefix="ray-", dir="/tmp")  # short: Ray's socket paths live under it
    started = time.monotonic()
    head = _start_node(["--head", "--node-ip-address=127.0.0.1", f"--port={port}", "--include-dashboard=false"],
                       temp_dir, head=True)
    nodes = [head]
    try:
        _wait_for_nodes(address, 1)
        nodes.append(_start_node([f"--address={address}", "--node-ip-address=127.0.0.1"], temp_dir, head=False))
        _wait_for_nodes(address, 2)
        result = run(TINY, tiny_terrain, _outputs(tmp_path), address=address)
        addresses = _listening([process for node in nodes for process in _group(node)])
    finally:
        for node in reversed(nodes):
            _stop(node)
        shutil.rmtree(temp_dir, ignore_errors=True)
    print(f"two-node cluster: started, ran the tiny grid and stopped in {time.monotonic() - started:.1f} s")
    assert addresses == {"127.0.0.1"}, f"the cluster's servers listen on {sorted(addresses)}"
    assert sorted(result["trained"]) == sorted(VARIANTS)
    placed = {json.loads((tmp_path / "timing" / f"{variant}.json").read_text())["ray_node_id"] for variant in VARIANTS}
    assert len(placed) == 2, f"every variant ran on one node: {placed}"
    source, _ = local_run
    assert _results(tmp_path / "ablate") == _results(source / "ablate")
    assert (tmp_path / "ablate" / GRID_FILE).read_bytes() == (source / "ablate" / GRID_FILE).read_bytes()


# --- the student seed sweep on the same mechanism ----------------------------------------------------------

def test_a_student_seed_sweep_trains_each_seed_once(tiny_terrain: Path, tmp_path: Path):
    from pipeline.runs import student_sweep
    from pipeline.runs.rollouts import run as run_rollouts
    from pipeline.teacher.train import TeacherOutputs, train_teacher

    train_teacher(TINY, tiny_terrain, TeacherOutputs(tmp_path / "teacher", tmp_path / "ckpt", tmp_path / "t.csv"), False)
    run_rollouts(TINY, tmp_path / "teacher", tiny_terrain, tmp_path / "rollouts", tmp_path / "rollouts.json")
    inputs = {"rollouts": tmp_path / "rollouts", "teacher": tmp_path / "teacher", "terrain": tiny_terrain}
    out, timing = tmp_path / "sweep", tmp_path / "timing"
    assert student_sweep.run(TINY, [0, 1], inputs, out, timing) == {"trained": [0, 1], "kept": []}
    for seed in (0, 1):
        metrics = json.loads((out / f"seed{seed}" / "metrics.json").read_text())
        assert set(metrics["student_vs_teacher"]) == set(metrics["levels"]["teacher"])
        assert json.loads((out / f"seed{seed}" / "config.json").read_text())["params"]["student"]["seed"] == seed
        record = json.loads((timing / f"seed{seed}.json").read_text())
        assert {"host", "cpu", "ray_node_id"} <= set(record)
        assert record["platform"] == {key: describe()[key] for key in NUMERIC_KEYS}
    assert (out / "seed0" / "training.csv").read_bytes() != (out / "seed1" / "training.csv").read_bytes()
    assert student_sweep.run(TINY, [1, 0], inputs, out, timing) == {"trained": [], "kept": [1, 0]}
    elsewhere, here = tmp_path / "elsewhere.json", tmp_path / "here.json"
    elsewhere.write_text(json.dumps({**describe(), "torch_cpu_capability": "SOME_OTHER_KERNELS"}))
    here.write_text(json.dumps(describe()))
    with pytest.raises(student_sweep.PlatformMismatch,
                       match=r"student seed 2: this machine is not the required platform \(torch_cpu_capability: "
                             r"SOME_OTHER_KERNELS -> .*\); nothing was trained"):
        student_sweep.run(TINY, [2], inputs, out, timing, platform=elsewhere)
    assert not (out / "seed2").exists() and not (timing / "seed2.json").exists()
    assert student_sweep.run(TINY, [0], inputs, out, timing, platform=here) == {"trained": [], "kept": [0]}
    with pytest.raises(ParamsError, match=r"--seeds: expected distinct non-negative integers, got \[0, 0\]"):
        student_sweep.run(TINY, [0, 0], inputs, out, timing)
