"""``lamarckctl fingerprint``: this machine's arithmetic, and the one line other commands print.

A run's lifetimes reproduce bit for bit only where the arithmetic matches
(:mod:`lamarckctl.arithmetic`); the fingerprint names it. ``learn`` and ``bench`` print it with
the fitness they report, ``run`` and ``resume`` record it in the store.
"""

from __future__ import annotations

from typing import Any

from lamarckctl.cli.options import JSON, PHYSICS

__all__ = ["fingerprint", "arithmetic_report", "arithmetic_line"]


def arithmetic_report(physics: str = "mujoco") -> dict[str, Any]:
    """This process's fingerprint for ``physics``, JSON-ready: key, summary, pinned, note."""
    from lamarckctl.arithmetic import current

    fp = current(physics)
    a = fp.payload["arithmetic"]
    return {
        "fingerprint": fp.key,
        "summary": fp.summary,
        "portable": fp.payload["portable"],
        "note": a["note"],
    }


def _verdict(portable: bool, note: str) -> str:
    """``portable`` or ``machine-dependent``, with the pin's note. The switch turned off on a
    CPU whose own kernels are the portable ones still computes portable bits: it says so."""
    if portable and note.endswith("=native"):
        note += ", but this CPU's own kernels are the portable ones"
    return ("portable" if portable else "machine-dependent") + (f" ({note})" if note else "")


def arithmetic_line(rep: dict[str, Any] | None = None) -> str:
    """One line: whether the arithmetic is portable, its fingerprint, and why not if it is not."""
    rep = rep or arithmetic_report()
    return f"{_verdict(rep['portable'], rep['note'])}, fingerprint {rep['summary']}"


def fingerprint(as_json: bool = JSON, physics: str | None = PHYSICS) -> None:
    """Show this machine's floating-point fingerprint: kernels, versions and a probe's bits.

    Two machines give the same results bit for bit only when their fingerprint keys match;
    a run refuses workers, and `resume`, on another key (docs/reproducing.md). With --physics
    warp: the warp engine's (its device and Warp versions too; docs/gpu.md).
    """
    from lamarckctl.arithmetic import current
    from lamarckctl.cli.console import out, print_json
    from lamarckctl.sim.physics import require_physics

    require_physics(physics or "mujoco")
    fp = current(physics or "mujoco")
    if as_json:
        print_json({"key": fp.key, **fp.payload})
        return
    p = fp.payload
    a = p["arithmetic"]
    rows = [
        ("fingerprint", fp.key),
        ("arithmetic", _verdict(p["portable"], a["note"])),
        ("kernel chosen by", f"{a['kernel_source']} (BLAS), {a['simd_source']} (ufuncs)"),
        (
            "BLAS",
            "; ".join(f"{b['library']}: OpenBLAS {b['version']} {b['kernel']}" for b in p["blas"]),
        ),
        ("ufuncs", p["simd"]),
        ("versions", ", ".join(f"{k} {v}" for k, v in p["versions"].items())),
        ("C library", p["libc"]),
        ("CPU", f"{p['cpu']['model']} ({p['cpu']['flags']}), {p['machine']}"),
        ("probe", ", ".join(f"{k} {v}" for k, v in p["probe"].items())),
    ]
    if "physics" in p:
        w = p["physics"]
        rows.insert(
            1,
            (
                "physics",
                f"warp, {w['precision']}, on {w['device']} ({w['name']}, "
                f"{w['arch']}), Warp {w['warp']}, MuJoCo Warp {w['mujoco_warp']}",
            ),
        )
    if a.get("emulated"):
        rows.insert(3, ("emulated CPU kernel", str(a["emulated"])))
    if p["env"]:
        rows.append(("environment", " ".join(f"{k}={v}" for k, v in p["env"].items())))
    width = max(len(k) for k, _ in rows)
    for k, v in rows:
        out.print(f"{k:<{width}}  {v}", markup=False)
