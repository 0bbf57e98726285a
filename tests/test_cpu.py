"""The import-time CPU check of the x86-64-v3 extension (``pinchgrasp._cpu``)."""

from __future__ import annotations

import pytest

from pinchgrasp import _cpu

# The flags line of an AMD EPYC (Zen 4) and of an Intel Sandy Bridge (2011, before AVX2).
ZEN4 = (
    "processor\t: 0\nflags\t\t: fpu vme de pse tsc msr pae mce cx8 apic sep mtrr sse sse2 ht "
    "syscall nx mmxext lm pni pclmulqdq ssse3 fma cx16 sse4_1 sse4_2 x2apic movbe popcnt aes "
    "xsave avx f16c rdrand lahf_lm abm bmi1 avx2 bmi2 avx512f\n"
)
SANDY_BRIDGE = (
    "processor\t: 0\nflags\t\t: fpu vme de pse tsc msr sse sse2 ht syscall nx lm pni pclmulqdq "
    "ssse3 cx16 sse4_1 sse4_2 popcnt aes xsave avx lahf_lm\n"
)


def test_a_cpu_with_every_x86_64_v3_flag_misses_none() -> None:
    assert _cpu.missing_flags(ZEN4) == []


def test_a_cpu_before_avx2_misses_the_v3_flags_by_name() -> None:
    assert _cpu.missing_flags(SANDY_BRIDGE) == [
        "abm",
        "avx2",
        "bmi1",
        "bmi2",
        "f16c",
        "fma",
        "movbe",
    ]


def test_text_without_a_flags_line_is_not_judged() -> None:
    assert _cpu.missing_flags("processor\t: 0\nmodel name\t: something\n") == []


def test_the_check_raises_import_error_naming_the_missing_flags(
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    monkeypatch.delenv("PINCHGRASP_SKIP_CPU_CHECK", raising=False)
    monkeypatch.setattr(_cpu.sys, "platform", "linux")
    monkeypatch.setattr(_cpu.platform, "machine", lambda: "x86_64")
    monkeypatch.setattr(_cpu.Path, "read_text", lambda *_a, **_k: SANDY_BRIDGE)
    with pytest.raises(ImportError, match="avx2, bmi1, bmi2, f16c, fma, movbe"):
        _cpu.check()
    monkeypatch.setenv("PINCHGRASP_SKIP_CPU_CHECK", "1")
    _cpu.check()  # skipped: no error


def test_this_machine_passes_the_check() -> None:
    # The package imported, so the check passed here; it must also pass when called again.
    _cpu.check()
