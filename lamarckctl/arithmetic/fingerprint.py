"""A machine's floating-point fingerprint: which kernels compute, and a short computation's bits.

Two processes give the same lifetime bit for bit only when they compute with the same
arithmetic: the same OpenBLAS kernel, numpy's ufunc dispatch, C library (libm), the same
versions of numpy, scipy, MuJoCo and cmaes, and the same CPU architecture. The fingerprint
records all of that and a probe: a fixed computation through each of them (BLAS products and an
eigendecomposition, numpy's SIMD ufuncs, libm and numpy's normal draws, a short MuJoCo episode
of the gecko under a fixed controller, a few CMA-ES generations of the default engine), hashed
to the bit. Its :attr:`Fingerprint.key` covers the parts that change results; the CPU's model and
the host are recorded but not in the key (portable arithmetic makes them irrelevant).

A key match is necessary for two machines to agree bit for bit and, by the probe, strong
evidence for it; it is not a proof (the probe is small). The whole computation takes well under
a second and runs once per process (:func:`current`).
"""

from __future__ import annotations

import hashlib
import json
import math
import os
import platform
from dataclasses import dataclass
from functools import lru_cache
from pathlib import Path
from typing import Any

from lamarckctl.arithmetic.pin import Pin, current_pin

__all__ = ["Fingerprint", "current", "compute", "probe", "describe_key"]

#: Environment variables that choose kernels; recorded as found.
KERNEL_VARS = (
    "OPENBLAS_CORETYPE",
    "OPENBLAS_L2_SIZE",
    "NPY_ENABLE_CPU_FEATURES",
    "NPY_DISABLE_CPU_FEATURES",
)


@dataclass(frozen=True)
class Fingerprint:
    """One process's arithmetic.

    Attributes:
        key: 16 hex digits over every field that changes results (see :func:`compute`).
        payload: everything recorded, JSON-ready: ``portable`` (the portable kernels are the
            ones running), ``arithmetic`` (the pin), ``blas`` (each
            loaded OpenBLAS: library, version, kernel), ``simd`` (numpy's dispatch
            of float64 tanh), ``env`` (the kernel variables), ``versions``, ``libc``,
            ``machine``, ``cpu`` (model and flags, not keyed), ``probe`` (digest per part);
            for the warp engine also ``physics`` (device, its name, Warp's versions).
    """

    key: str
    payload: dict[str, Any]

    @property
    def summary(self) -> str:
        """One line: key, kernel, SIMD, MuJoCo and how it was chosen."""
        p = self.payload
        if "physics" in p:
            w = p["physics"]
            return (
                f"{self.key} (warp engine, float32, on {w['device']} {w['name']}, Warp "
                f"{w['warp']}, MuJoCo Warp {w['mujoco_warp']}; settle on MuJoCo "
                f"{p['versions'].get('mujoco')})"
            )
        kernels = "/".join(sorted({b["kernel"] for b in p.get("blas", [])})) or "no BLAS"
        how = "portable" if p["portable"] else f"not portable: {p['arithmetic']['kernel_source']}"
        return (
            f"{self.key} ({kernels} kernels, {p['simd']} ufuncs, MuJoCo "
            f"{p['versions'].get('mujoco')}, {p['libc']}, {how})"
        )

    def to_json(self) -> str:
        return json.dumps({"key": self.key, **self.payload}, sort_keys=True)

    @classmethod
    def from_json(cls, text: str | dict[str, Any]) -> Fingerprint:
        data = dict(json.loads(text) if isinstance(text, str) else text)
        key = str(data.pop("key"))
        return cls(key, data)


def describe_key(key: str, payload: dict[str, Any] | None) -> str:
    """``key`` with its one-line summary when the payload is known."""
    return Fingerprint(key, payload).summary if payload else key


def _digest(*parts: Any) -> str:
    import numpy as np

    h = hashlib.sha256()
    for part in parts:
        h.update(np.ascontiguousarray(np.asarray(part, dtype=np.float64)).tobytes())
    return h.hexdigest()[:12]


def probe() -> dict[str, str]:
    """The bits of a fixed computation through each part of the arithmetic, as short digests.

    ``blas``: products (gemm, syrk, gemv, dot) and a symmetric eigendecomposition in numpy's
    OpenBLAS; ``simd``: numpy's dispatched ufuncs (tanh, exp, log, sin); ``libm``: the C
    library's functions through Python and numpy's normal draws (the ziggurat's tails);
    ``mujoco``: the gecko's short episode under two fixed controllers (physics, contacts,
    the controller's forward pass); ``cma``: four generations of the default CMA-ES engine
    with an eigendecomposition each.
    """
    import numpy as np

    from lamarckctl.body.examples import example
    from lamarckctl.brain.layout import BrainLayout
    from lamarckctl.config import EpisodeSettings
    from lamarckctl.learn.fast import FastEngine
    from lamarckctl.learn.state import default_state
    from lamarckctl.sim.episode import EpisodeRunner

    rng = np.random.default_rng(20261221)
    a = rng.random((24, 192)) - 0.5
    m = a.T @ a + np.eye(192)
    x = rng.random(192)
    w, v = np.linalg.eigh(m[:96, :96])
    blas = _digest(a @ m, m @ x, x @ x, np.linalg.norm(x), w, np.abs(v))

    u = rng.uniform(-4.0, 4.0, 4096)
    simd = _digest(np.tanh(u), np.exp(u), np.log(np.abs(u) + 1e-3), np.sin(u))

    pts = [i / 7.0 - 3.0 for i in range(256)]
    libm = _digest(
        [math.exp(t) for t in pts],
        [math.sin(t) for t in pts],
        [math.atan2(t, 1.5) for t in pts],
        np.random.default_rng(7).standard_normal(4096),
    )

    body = example("gecko")
    episode = EpisodeSettings(settle_steps=50, active_steps=300)
    n = BrainLayout(body.n_hinges, False).n_params
    params = np.random.default_rng(11).uniform(-1.0, 1.0, (2, n))
    batch = EpisodeRunner(body, episode).evaluate(params)
    mujoco = _digest(batch.fitness, batch.contacts, batch.height_penalty)

    engine = FastEngine(default_state(48, 0.5), 8, np.random.default_rng(3), eig_mode="every")
    for _ in range(4):
        xs = engine.ask()
        engine.tell(xs, -np.sum((xs - 0.25) ** 2, axis=1))
    s = engine.state()
    cma = _digest(s.mean, s.cov, s.sigma, s.p_sigma)
    return {"blas": blas, "simd": simd, "libm": libm, "mujoco": mujoco, "cma": cma}


def _cpu() -> dict[str, str]:
    model, flags = platform.processor() or platform.machine(), ""
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name") and model in ("", platform.machine()):
                model = line.split(":", 1)[1].strip()
            elif line.startswith("flags") and not flags:
                have = set(line.split(":", 1)[1].split())
                flags = " ".join(f for f in ("avx", "avx2", "fma", "avx512f") if f in have)
    except OSError:
        pass
    return {"model": model, "flags": flags}


def _version(dist: str) -> str | None:
    from importlib import metadata  # here: every command imports this package at start

    try:
        return metadata.version(dist)
    except metadata.PackageNotFoundError:
        return None


def warp_probe() -> tuple[dict[str, Any], str]:
    """The warp engine's part of a fingerprint: its device and versions, and a short episode's bits.

    The snake's short episode under fixed controllers on MuJoCo Warp (float32), on the device
    the warp engine uses; the snake drags its hinges, so the onset kernel is in the bits too.
    The first call compiles Warp's kernels for it (cached on disk).
    """
    import numpy as np

    from lamarckctl.body.examples import example
    from lamarckctl.brain.layout import BrainLayout
    from lamarckctl.config import EpisodeSettings
    from lamarckctl.sim.warp_engine import PROBE_WORLDS, WarpEpisodeRunner, device_info

    body = example("snake")
    episode = EpisodeSettings(settle_steps=50, active_steps=100, physics="warp")
    n = BrainLayout(body.n_hinges, False).n_params
    params = np.random.default_rng(11).uniform(-1.0, 1.0, (PROBE_WORLDS, n))
    batch = WarpEpisodeRunner(body, episode, n_worlds=PROBE_WORLDS).evaluate(params)
    info = {
        "engine": "warp",
        "precision": "float32",
        **device_info(),
        "warp": _version("warp-lang"),
        "mujoco_warp": _version("mujoco-warp"),
    }
    return info, _digest(batch.fitness, batch.contacts)


def compute(pin: Pin | None = None, physics: str = "mujoco") -> Fingerprint:
    """This process's fingerprint (about half a second; :func:`current` caches it).

    Args:
        pin: the arithmetic's pin; None = this process's.
        physics: the episode engine the lifetimes use. ``mujoco`` (MuJoCo's C engine) keys
            what it always did; ``warp`` adds the warp engine (device, versions, float32, a
            probe on the device), so its lifetimes never pass for the C engine's.
    """
    import numpy as np
    import scipy.linalg  # noqa: F401  (loads scipy's OpenBLAS, so both are always reported)
    from numpy.lib.introspect import opt_func_info
    from threadpoolctl import threadpool_info, threadpool_limits

    pin = pin or current_pin()
    with threadpool_limits(limits=1):  # as in a lifetime: one BLAS thread
        bits = probe()
    blas = sorted(
        (
            {
                "library": Path(str(i.get("filepath", ""))).parent.name.replace(".libs", ""),
                "version": str(i.get("version")),
                "kernel": str(i.get("architecture")),
            }
            for i in threadpool_info()
            if i.get("user_api") == "blas"
        ),
        key=lambda b: (b["library"], b["version"], b["kernel"]),
    )
    # A numpy built without dispatch has no entry: its ufuncs run the baseline code.
    simd = str(
        opt_func_info(func_name="^tanh$").get("tanh", {}).get("dd", {}).get("current", "baseline")
    )
    libc = " ".join(p for p in platform.libc_ver() if p) or "unknown"
    versions = {
        "python": platform.python_version(),
        "numpy": np.__version__,
        "scipy": _version("scipy"),
        "mujoco": _version("mujoco"),
        "cmaes": _version("cmaes"),
    }
    from lamarckctl.arithmetic.pin import PORTABLE_KERNEL, PORTABLE_SIMD

    # Portable is what runs, not what was asked for: a site's OPENBLAS_CORETYPE=Zen loads the
    # Haswell kernels too.
    portable = (
        bool(blas)
        and all(b["kernel"] == PORTABLE_KERNEL for b in blas)
        and simd == PORTABLE_SIMD
        and "OPENBLAS_L2_SIZE" not in os.environ
    )
    payload: dict[str, Any] = {
        "portable": portable,
        "arithmetic": {
            "mode": pin.mode,
            "pinned": pin.pinned,
            "kernel_source": pin.kernel_source,
            "simd_source": pin.simd_source,
            "emulated": pin.emulated,
            "note": pin.note,
        },
        "blas": blas,
        "simd": simd,
        "env": {v: os.environ[v] for v in KERNEL_VARS if v in os.environ},
        "versions": versions,
        "libc": libc,
        "machine": platform.machine(),
        "cpu": _cpu(),
        "probe": bits,
    }
    keyed: dict[str, Any] = {
        "blas": [(b["library"], b["version"], b["kernel"]) for b in blas],
        "simd": simd,
        "l2": os.environ.get("OPENBLAS_L2_SIZE"),
        "versions": {k: v for k, v in versions.items() if k != "python"},
        "libc": libc,
        "machine": payload["machine"],
        "probe": payload["probe"],
    }
    if physics != "mujoco":
        info, warp_bits = warp_probe()
        payload["physics"] = info
        payload["probe"] = {**payload["probe"], "warp": warp_bits}
        # The device's name is keyed: float32 kernels differ between GPU models.
        keyed["physics"] = info
        keyed["probe"] = payload["probe"]
    key = hashlib.sha256(json.dumps(keyed, sort_keys=True).encode()).hexdigest()[:16]
    return Fingerprint(key, payload)


@lru_cache(maxsize=2)
def current(physics: str = "mujoco") -> Fingerprint:
    """This process's fingerprint for lifetimes on ``physics``, computed once per engine."""
    return compute(physics=physics)
