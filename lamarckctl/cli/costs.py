"""The "projected cost" block that ``init`` and ``run --dry-run`` print before anything runs."""

from __future__ import annotations

from collections.abc import Sequence
from typing import TYPE_CHECKING, Any

if TYPE_CHECKING:
    from lamarckctl.config import ExperimentConfig

__all__ = ["projected_cost", "print_projected_cost"]


def _size(n: float) -> str:
    for unit, scale in (("TB", 1e12), ("GB", 1e9), ("MB", 1e6)):
        if n >= scale:
            return f"{n / scale:.3g} {unit}"
    return f"{n / 1e3:.3g} kB"


def projected_cost(cfg: ExperimentConfig, runs: Sequence[str] = ()) -> dict[str, Any]:
    """The projection of one run of ``cfg`` and, for ``runs`` (their inheritances), the total."""
    from lamarckctl.driver.projection import project

    proj = project(cfg)
    out: dict[str, Any] = {
        "upper_bound": True,
        "n_params": proj.n_params,
        "covariance": cfg.store.covariance,
        "codec": cfg.store.codec,
        "final_covariance_as": proj.final_codec,
        "per_run": {
            "lifetimes": proj.individuals,
            "physics_steps": proj.physics_steps,
            "store_bytes": {
                "darwin": round(proj.darwin_bytes),
                "lamarck": round(proj.lamarck_bytes),
            },
        },
    }
    if runs:
        out["these_runs"] = {
            "runs": len(runs),
            "lifetimes": proj.individuals * len(runs),
            "physics_steps": proj.physics_steps * len(runs),
            "store_bytes": round(sum(proj.run_bytes(r) for r in runs)),
        }
    return out


def print_projected_cost(cost: dict[str, Any]) -> None:
    """Print :func:`projected_cost` as a few lines on stdout."""
    from lamarckctl.cli.console import out

    per = cost["per_run"]
    sizes = per["store_bytes"]
    lines = [
        f"projected cost (upper bounds: every body viable, with P = {cost['n_params']} "
        "controller parameters):",
        f"  per run: {per['lifetimes']:,} lifetimes, {per['physics_steps']:.3g} physics steps, "
        f"store {_size(sizes['darwin'])} (darwin) or {_size(sizes['lamarck'])} (lamarck) "
        f"with covariance = {cost['covariance']}, final C as {cost['final_covariance_as']}",
    ]
    if "these_runs" in cost:
        t = cost["these_runs"]
        lines.append(
            f"  these {t['runs']} runs: {t['lifetimes']:,} lifetimes, "
            f"{t['physics_steps']:.3g} physics steps, store {_size(t['store_bytes'])}"
        )
    for line in lines:
        out.print(line, markup=False)
