"""What decides a run's floating-point bytes besides its code and inputs: the CPU and the numeric libraries.

The same code, params and inputs give the same bytes on one kind of machine (README, "Same inputs, same
bytes"), but not on another: torch picks its kernels by the CPU's vector extensions and MKL by its vendor as
well, so the sums inside a matrix product run in another order and the last bit of a result moves. A policy
on rough terrain turns that bit into another trajectory within a second. `describe` records what such kernels
are chosen by, so that `quadrl verify` can tell a change of machine from a change of results.
"""

import json
import platform
from pathlib import Path

from pipeline.cluster import cpu_model
from pipeline.errors import PipelineError

ISA_FLAGS = ("sse4_2", "avx", "avx2", "fma", "avx512f", "avx512bw", "avx512vl", "avx512_vnni", "avx512_bf16",
             "amx_tile", "amx_bf16", "asimd", "sve")
"""The vector extensions that decide which kernels torch, MKL, OpenBLAS and numpy run (as /proc/cpuinfo names them)."""
NUMERIC_KEYS = ("machine", "cpu_vendor", "isa", "torch_cpu_capability", "torch", "numpy", "mujoco")
"""The parts of a description that change floating-point results; the CPU's model name is only reported."""


class PlatformError(PipelineError):
    """A platform record that cannot be read."""


def _cpuinfo() -> dict[str, str]:
    """The first value of every field of /proc/cpuinfo, read once ({} where there is none). `cpu_model` keeps its
    own reader in `pipeline/cluster.py`, which the stages import: changing it there would rerun them."""
    fields: dict[str, str] = {}
    try:
        with open("/proc/cpuinfo") as handle:
            for line in handle:
                key, _, value = line.partition(":")
                fields.setdefault(key.strip(), value.strip())
    except OSError:
        pass
    return fields


def describe() -> dict[str, object]:
    """This machine's floating-point platform: CPU, vector extensions, torch's kernel level, library versions."""
    import mujoco
    import numpy
    import torch

    cpuinfo = _cpuinfo()
    flags = set((cpuinfo.get("flags") or cpuinfo.get("Features") or "").split())
    return {
        "cpu": cpu_model(),
        "cpu_vendor": cpuinfo.get("vendor_id"),
        "machine": platform.machine(),
        "isa": [flag for flag in ISA_FLAGS if flag in flags],
        "torch_cpu_capability": torch.backends.cpu.get_cpu_capability(),
        "torch": torch.__version__,
        "numpy": numpy.__version__,
        "mujoco": mujoco.__version__,
    }


def read_description(path: Path) -> dict[str, object]:
    """A platform record written by `quadrl platform` (a JSON mapping; unknown parts may be null)."""
    try:
        record = json.loads(Path(path).read_text(encoding="utf-8"))
    except FileNotFoundError:
        raise PlatformError(f"{path}: no such platform record (`quadrl platform --out {path}` writes one)") from None
    except (UnicodeDecodeError, ValueError) as error:
        raise PlatformError(f"{path}: not a JSON platform record ({error})") from None
    if not isinstance(record, dict):
        raise PlatformError(f"{path}: a platform record must be a JSON mapping, not {type(record).__name__}")
    return record


def numeric_differences(reference: dict[str, object], current: dict[str, object]) -> list[str] | None:
    """`key: reference -> current` for every numeric part known on both sides that differs; None when no part
    is known on both sides (the platforms cannot be compared)."""
    known = [key for key in NUMERIC_KEYS if reference.get(key) is not None and current.get(key) is not None]
    if not known:
        return None
    return [f"{key}: {reference[key]} -> {current[key]}" for key in known if reference[key] != current[key]]


def numeric_part(description: dict[str, object]) -> dict[str, object]:
    """The parts of a description that change floating-point results (NUMERIC_KEYS; None where unknown)."""
    return {key: description.get(key) for key in NUMERIC_KEYS}


def platform_mismatch(required: dict[str, object], current: dict[str, object]) -> str | None:
    """Why `current` is not the `required` platform (a difference, or nothing to compare them by); None when it is."""
    differences = numeric_differences(required, current)
    if differences is None:
        return (f"the required platform record names none of {', '.join(NUMERIC_KEYS)}, so it cannot be compared "
                "with this machine's")
    if differences:
        return f"this machine is not the required platform ({'; '.join(differences)})"
    return None
