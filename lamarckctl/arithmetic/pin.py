"""Portable arithmetic: the process's floating-point kernels, fixed before numpy loads.

A lifetime's bits depend on the kernels the libraries pick for the CPU (docs/reproducing.md,
"What depends on the machine"): numpy's OpenBLAS chooses its BLAS/LAPACK kernel per CPU
(SkylakeX on an AVX-512 CPU, Haswell on an AVX2 one, ...), and numpy dispatches ``tanh`` and
other ufuncs to the widest SIMD the CPU has. Both choices happen once, when the libraries load,
from the environment. :func:`pin_kernels` writes that environment for this process and every
process it starts, so that every x86-64 CPU with AVX2 and FMA computes with the same kernels:

- ``OPENBLAS_CORETYPE=Haswell``: the AVX2/FMA kernels (numpy's and scipy's OpenBLAS read it);
- ``NPY_ENABLE_CPU_FEATURES=X86_V3``: numpy's ufuncs dispatched no wider than AVX2/FMA;
- one BLAS thread where a lifetime runs (:func:`lamarckctl.workers.lifetime.learn_body`).

What the site has set is respected, never overridden or unset: a site sets ``OPENBLAS_CORETYPE``
or ``OPENBLAS_L2_SIZE`` because some OpenBLAS builds compute wrong results or crash on its
processors. Such a process runs the site's kernel and says so (the fingerprint records it, so its
lifetimes are never mixed with those of another arithmetic). A CPU without AVX2/FMA, another
architecture, or a process that imported numpy before lamarckctl runs unpinned and says why.

``LAMARCKCTL_ARITHMETIC=native`` turns the pin off (results then depend on the machine).

This module imports nothing heavy and must stay so: it runs first, from ``lamarckctl/__init__``.
"""

from __future__ import annotations

import os
import platform
import sys
from collections.abc import MutableMapping
from dataclasses import dataclass
from pathlib import Path

__all__ = [
    "Pin",
    "pin_kernels",
    "current_pin",
    "PORTABLE_KERNEL",
    "PORTABLE_SIMD",
    "SWITCH",
    "EMULATE",
]

#: The variables through which OpenBLAS takes its kernel and cache size (a site's to set).
KERNEL_VAR, L2_VAR = "OPENBLAS_CORETYPE", "OPENBLAS_L2_SIZE"
#: The OpenBLAS kernel of portable arithmetic (needs AVX2 and FMA).
PORTABLE_KERNEL = "Haswell"
#: numpy's widest ufunc dispatch in portable arithmetic: x86-64-v3 (AVX2, FMA, ...).
PORTABLE_SIMD = "X86_V3"
#: The switch: ``portable`` (default) or ``native``.
SWITCH = "LAMARCKCTL_ARITHMETIC"
#: Tells child processes that OPENBLAS_CORETYPE (and NPY_ENABLE_CPU_FEATURES) came from a
#: lamarckctl parent, not the site: ``pinned:Haswell`` or ``emulated:<kernel>``.
_MARK = "LAMARCKCTL_PINNED"
#: Test hook (the cross-kernel tests, ``make test-machines``): the OpenBLAS kernel this process's
#: CPU "would pick" — as if it ran on another CPU. A comma-separated list gives each process that
#: claims a slot in ``LAMARCKCTL_EMULATE_KERNEL_DIR`` the next kernel of the list. Ignored when
#: the site has set ``OPENBLAS_CORETYPE``; overridden by the pin, as a real CPU's choice is.
EMULATE = "LAMARCKCTL_EMULATE_KERNEL"
_EMULATE_DIR = "LAMARCKCTL_EMULATE_KERNEL_DIR"

#: The CPU flags (Linux /proc/cpuinfo names) x86-64-v3 needs.
_V3_FLAGS = ("avx", "avx2", "bmi1", "bmi2", "f16c", "fma", "abm", "movbe", "xsave")


@dataclass(frozen=True)
class Pin:
    """What this process's arithmetic was set to when lamarckctl loaded.

    Attributes:
        mode: ``portable`` or ``native`` (the switch).
        pinned: True when the portable kernels are in force (the pin, or a site setting equal
            to them, or a parent process's pin).
        kernel_source: who chose the OpenBLAS kernel: ``pinned``, ``site`` (OPENBLAS_CORETYPE
            was set before lamarckctl), ``emulated`` (the test hook, native mode) or ``cpu``.
        simd_source: who chose numpy's ufunc dispatch: ``pinned``, ``site`` or ``cpu``.
        emulated: the kernel the test hook gave this process's CPU, if any.
        note: why the portable kernels are not in force, or what the site set ('' if pinned).
    """

    mode: str
    pinned: bool
    kernel_source: str
    simd_source: str
    emulated: str | None
    note: str


def _cpu_flags() -> set[str] | None:
    try:
        text = Path("/proc/cpuinfo").read_text()
    except OSError:
        return None
    for line in text.splitlines():
        if line.startswith("flags"):
            return set(line.split(":", 1)[1].split())
    return None


def _claim_emulated(env: MutableMapping[str, str]) -> str | None:
    """The kernel the test hook gives this process, claiming the next free slot if listed."""
    kernels = [k for k in env.get(EMULATE, "").split(",") if k]
    if len(kernels) <= 1:
        return kernels[0] if kernels else None
    slots = Path(env.get(_EMULATE_DIR) or ".")
    for i in range(256):
        try:
            fd = os.open(slots / f"slot-{i}", os.O_CREAT | os.O_EXCL | os.O_WRONLY)
        except FileExistsError:
            continue
        os.close(fd)
        return kernels[i % len(kernels)]
    return kernels[0]


def pin_kernels(
    env: MutableMapping[str, str] | None = None, numpy_loaded: bool | None = None
) -> Pin:
    """Fix this process's kernels in ``env`` (``os.environ``) before numpy loads.

    Args:
        env: the environment to read and write; ``os.environ`` by default (children inherit it).
        numpy_loaded: whether numpy is already imported (then nothing is written: too late for
            this process); None = look in ``sys.modules``.

    Returns:
        What was decided, for the fingerprint and for the messages of ``learn`` and ``run``.
    """
    env = os.environ if env is None else env
    loaded = ("numpy" in sys.modules) if numpy_loaded is None else numpy_loaded
    mode = "native" if env.get(SWITCH, "portable").strip().lower() == "native" else "portable"
    # What a lamarckctl parent process wrote (the mark says what) is ours to rewrite; anything
    # else, or a value changed since (a job's environment on a cluster node), is the site's.
    kind, _, written = env.get(_MARK, "").partition(":")
    mark = kind if kind in ("pinned", "emulated") and written else ""
    if mark and env.get("OPENBLAS_CORETYPE") != written:
        mark = ""
    site_kernel = None if mark else env.get("OPENBLAS_CORETYPE")
    site_simd = env.get("NPY_ENABLE_CPU_FEATURES") or env.get("NPY_DISABLE_CPU_FEATURES")
    if mark == "pinned" and site_simd == PORTABLE_SIMD and not env.get("NPY_DISABLE_CPU_FEATURES"):
        site_simd = None
    kernel_source = "site" if site_kernel else "cpu"
    simd_source = "site" if site_simd else "cpu"
    if loaded:
        if mark == "pinned":
            return Pin(mode, True, "pinned", "pinned", None, "")
        note = "numpy was imported before lamarckctl, so its kernels are the CPU's own"
        return Pin(mode, False, kernel_source, simd_source, None, note)

    emulated = None if site_kernel else _claim_emulated(env)
    if mode == "native":
        env.pop(_MARK, None)
        if mark == "pinned":  # a portable parent's settings: not this process's choice
            env.pop("OPENBLAS_CORETYPE", None)
            env.pop("NPY_ENABLE_CPU_FEATURES", None)
        elif mark == "emulated":
            env.pop("OPENBLAS_CORETYPE", None)
        if emulated:
            env["OPENBLAS_CORETYPE"] = emulated
            env[_MARK] = f"emulated:{emulated}"
            kernel_source = "emulated"
        return Pin(mode, False, kernel_source, simd_source, emulated, f"{SWITCH}=native")

    machine = platform.machine().lower()
    flags = _cpu_flags()
    note = ""
    if machine not in ("x86_64", "amd64"):
        note = f"portable kernels are x86-64 only; this is {platform.machine()}"
    elif flags is None:
        note = "cannot read the CPU's flags (/proc/cpuinfo), so the kernels are the CPU's own"
    elif missing := [f for f in _V3_FLAGS if f not in flags]:
        note = f"this CPU lacks {', '.join(missing)}, so the portable (AVX2/FMA) kernels cannot run"
    if note:
        # Values a lamarckctl parent wrote for its own CPU (a job sent to another node) must
        # not reach this one: numpy refuses features the CPU lacks, OpenBLAS would crash.
        if mark:
            env.pop(_MARK, None)
            env.pop(KERNEL_VAR, None)
            if mark == "pinned":
                env.pop("NPY_ENABLE_CPU_FEATURES", None)
        return Pin(mode, False, kernel_source, simd_source, None, note)

    notes = []
    if site_kernel:
        if site_kernel.strip().lower() != PORTABLE_KERNEL.lower():
            notes.append(f"OPENBLAS_CORETYPE={site_kernel} set by the site is respected")
    else:
        env["OPENBLAS_CORETYPE"] = PORTABLE_KERNEL
        kernel_source = "pinned"
    if site_simd:
        if env.get("NPY_ENABLE_CPU_FEATURES", "").strip() != PORTABLE_SIMD:
            notes.append("the NPY_*_CPU_FEATURES the site set are respected")
    else:
        env["NPY_ENABLE_CPU_FEATURES"] = PORTABLE_SIMD
        simd_source = "pinned"
    if env.get("OPENBLAS_L2_SIZE"):
        notes.append(f"OPENBLAS_L2_SIZE={env['OPENBLAS_L2_SIZE']} set by the site is respected")
    if kernel_source == "pinned" and simd_source == "pinned":
        env[_MARK] = f"pinned:{PORTABLE_KERNEL}"
    else:
        env.pop(_MARK, None)
    return Pin(mode, not notes, kernel_source, simd_source, emulated, "; ".join(notes))


_CURRENT: Pin | None = None


def current_pin() -> Pin:
    """The decision :func:`pin_kernels` made when lamarckctl loaded in this process."""
    global _CURRENT
    if _CURRENT is None:
        _CURRENT = pin_kernels()
    return _CURRENT


def _set_current(value: Pin) -> None:
    global _CURRENT
    _CURRENT = value
