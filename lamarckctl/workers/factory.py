"""Choosing a back end by name (config key ``workers.backend`` or ``run --backend``)."""

from __future__ import annotations

import importlib.util
import os
import shutil

from lamarckctl.errors import ConfigError
from lamarckctl.workers.base import ProgressSink, Workers

__all__ = ["BACKENDS", "make_workers", "check_cluster"]

#: The back ends this installation offers.
BACKENDS: tuple[str, ...] = ("inline", "process")


def make_workers(
    backend: str,
    n_workers: int | None = None,
    on_progress: ProgressSink | None = None,
    cluster: str | None = None,
) -> Workers:
    """Start the workers of ``backend``.

    Args:
        backend: ``inline`` (in this process, one at a time) or ``process`` (a local pool).
        n_workers: pool size for ``process``; None = one per CPU core. Ignored by ``inline``.
        on_progress: receives CMA-generation progress of running lifetimes.
        cluster: a Dask cluster (``local:N``, ``slurm:N``, ``tcp://HOST:PORT`` or a scheduler
            file); when given, lifetimes run there and ``backend`` and ``n_workers`` are not
            used.

    Raises:
        ConfigError: an unknown back end or a worker count below 1.
    """
    if cluster is not None:
        return _dask_workers(cluster, on_progress)
    if n_workers is not None and n_workers < 1:
        raise ConfigError(f"--workers: must be at least 1, got {n_workers}")
    if backend == "inline":
        from lamarckctl.workers.inline import InlineWorkers

        return InlineWorkers(on_progress=on_progress)
    if backend == "process":
        from lamarckctl.workers.process import ProcessWorkers

        return ProcessWorkers(n_workers, on_progress=on_progress)
    raise ConfigError(f"--backend: must be one of {', '.join(BACKENDS)}, got {backend!r}")


def check_cluster(cluster: str, backend: str | None = None, n_workers: int | None = None) -> None:
    """Check a ``--cluster`` value and its company before anything is started or written.

    Raises:
        ConfigError: Dask is not installed, the value is malformed, or ``--backend`` or
            ``--workers`` was given too (the cluster decides where and how many).
    """
    if backend is not None:
        raise ConfigError("use either --cluster or --backend, not both")
    if n_workers is not None:
        raise ConfigError(
            "--workers: not used with --cluster (the cluster has its own workers; use local:N)"
        )
    spec = _dask_backend().parse_cluster(cluster)
    if spec.kind == "slurm":
        # Found, not imported: importing it replaces the SIGINT handler (see workers.slurm).
        if importlib.util.find_spec("dask_jobqueue") is None:
            raise ConfigError(
                "--cluster slurm:N needs dask-jobqueue: pip install 'lamarckctl[slurm]'"
            )
        if shutil.which("sbatch") is None:
            raise ConfigError("--cluster slurm:N: no sbatch on PATH; run on a SLURM submit host")
    if spec.kind == "file" and not os.path.exists(str(spec.target)):
        raise ConfigError(
            f"--cluster: scheduler file {spec.target} does not exist; start "
            f"`dask scheduler --scheduler-file {spec.target}` first"
        )


def _dask_backend():  # -> the lamarckctl.workers.dask_backend module
    # Imported here only: the default install has no Dask (extra ``lamarckctl[dask]``).
    try:
        from lamarckctl.workers import dask_backend
    except ImportError as exc:
        raise ConfigError(f"--cluster needs Dask ({exc}): pip install 'lamarckctl[dask]'") from None
    return dask_backend


def _dask_workers(cluster: str, on_progress: ProgressSink | None) -> Workers:
    return _dask_backend().DaskWorkers(cluster, on_progress=on_progress)
