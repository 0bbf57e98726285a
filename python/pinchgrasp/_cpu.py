"""The CPU check made before the compiled extension is loaded.

On x86-64 the extension is built for x86-64-v3 (``.cargo/config.toml``: AVX2,
FMA, BMI1/2, F16C, LZCNT, MOVBE; Intel Haswell and AMD Excavator on). On a CPU
without them its first vector instruction would kill the interpreter with an
illegal-instruction signal; this check turns that into an ``ImportError`` that
says what is missing and how to build for the CPU. It reads ``/proc/cpuinfo``
(Linux); elsewhere, or with ``PINCHGRASP_SKIP_CPU_CHECK=1`` (for a build made
with ``RUSTFLAGS="-C target-cpu=x86-64"``), it does nothing. It runs when this
module is imported, which ``pinchgrasp/__init__.py`` does first.
"""

from __future__ import annotations

import os
import platform
import sys
from pathlib import Path

#: ``/proc/cpuinfo`` flags of the x86-64-v3 level (with those of v2 below it).
X86_64_V3_FLAGS = frozenset(
    {
        # x86-64-v2
        "cx16",
        "lahf_lm",
        "popcnt",
        "sse4_1",
        "sse4_2",
        "ssse3",
        # x86-64-v3 (LZCNT is listed as "abm")
        "avx",
        "avx2",
        "bmi1",
        "bmi2",
        "f16c",
        "fma",
        "abm",
        "movbe",
        "xsave",
    }
)


def missing_flags(cpuinfo: str) -> list[str]:
    """Return the x86-64-v3 flags missing from the first ``flags`` line of ``cpuinfo``.

    Parameters
    ----------
    cpuinfo : str
        The text of ``/proc/cpuinfo``.

    Returns
    -------
    list of str
        The missing flags, sorted; empty when all are there, or when the text
        has no ``flags`` line (nothing to judge by).
    """
    for line in cpuinfo.splitlines():
        key, _, value = line.partition(":")
        if key.strip() == "flags":
            return sorted(X86_64_V3_FLAGS - set(value.split()))
    return []


def check() -> None:
    """Raise ``ImportError`` on an x86-64 Linux CPU without the extension's instructions.

    Raises
    ------
    ImportError
        When ``/proc/cpuinfo`` lacks an x86-64-v3 flag, naming the missing ones.
    """
    if os.environ.get("PINCHGRASP_SKIP_CPU_CHECK") == "1":
        return
    if not sys.platform.startswith("linux") or platform.machine().lower() not in (
        "x86_64",
        "amd64",
    ):
        return
    try:
        cpuinfo = Path("/proc/cpuinfo").read_text(encoding="utf-8", errors="replace")
    except OSError:
        return
    missing = missing_flags(cpuinfo)
    if missing:
        raise ImportError(
            "pinchgrasp's extension is built for x86-64-v3 CPUs (Intel Haswell, AMD "
            f"Excavator and later); this CPU lacks {', '.join(missing)}. Build it for this "
            'CPU with RUSTFLAGS="-C target-cpu=x86-64" python3 -m pip install . and import '
            "it with PINCHGRASP_SKIP_CPU_CHECK=1."
        )


check()
