"""Arithmetic: the floating-point kernels a process computes with, fixed and fingerprinted.

A stored number (a fitness, a CMA-ES state) is a function of the run's seed and config *and* of
the machine's arithmetic: the OpenBLAS kernel, numpy's SIMD dispatch, the C library, the library
versions (docs/reproducing.md). :mod:`~lamarckctl.arithmetic.pin` makes that arithmetic the same
on every x86-64 CPU with AVX2 and FMA, before numpy loads (portable arithmetic, the default);
:mod:`~lamarckctl.arithmetic.fingerprint` records a process's arithmetic with a short
computation's bits, so the store can tell machines apart and refuse to mix them.

Importing this package imports no numpy: ``lamarckctl/__init__`` runs the pin through it first.
The names below are imported when first used, so the pin loads nothing else.
"""

from __future__ import annotations

import importlib
from typing import TYPE_CHECKING, Any

if TYPE_CHECKING:
    from lamarckctl.arithmetic.fingerprint import Fingerprint, compute, current, describe_key
    from lamarckctl.arithmetic.pin import (
        PORTABLE_KERNEL,
        PORTABLE_SIMD,
        SWITCH,
        Pin,
        current_pin,
        pin_kernels,
    )

__all__ = [
    "Fingerprint",
    "Pin",
    "PORTABLE_KERNEL",
    "PORTABLE_SIMD",
    "SWITCH",
    "compute",
    "current",
    "current_pin",
    "describe_key",
    "pin_kernels",
]

_FINGERPRINT = {"Fingerprint", "compute", "current", "describe_key"}


def __getattr__(name: str) -> Any:
    if name not in __all__:
        raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
    home = "fingerprint" if name in _FINGERPRINT else "pin"
    return getattr(importlib.import_module(f"{__name__}.{home}"), name)
