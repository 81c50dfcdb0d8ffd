"""Morphological novelty against the run's archive, and combined fitness (SPEC §7.1).

The archive holds one descriptor vector (8 values in [0, 1], SPEC §8) for every individual ever
evaluated in the run. An individual's novelty is the Euclidean distance to its nearest *other*
entry (the mean over the k nearest for k > 1). "Other" means another entry, not another value:
an exact clone of an archived body is a different entry at distance 0 and scores 0. Novelty is
recomputed every generation for every candidate, parents included, because the archive grows.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
from scipy.spatial import cKDTree

__all__ = ["novelty_scores", "combined_fitness"]


def novelty_scores(archive: np.ndarray, members: Sequence[int], k: int = 1) -> np.ndarray:
    """Novelty of some archive entries against the whole archive.

    Args:
        archive: descriptor vectors (m, d), one row per individual of the run.
        members: row indices into ``archive`` of the individuals to score (each scores against
            every row but its own).
        k: number of nearest other entries averaged.

    Returns:
        Novelty (len(members),), float64. An individual alone in the archive scores 0; with
        fewer than k others it averages over those there are.
    """
    pts = np.asarray(archive, dtype=float)
    if pts.ndim != 2:
        raise ValueError(f"archive must be 2-D (entries, descriptors), got shape {pts.shape}")
    if k < 1:
        raise ValueError(f"k must be at least 1, got {k}")
    idx = np.asarray(members, dtype=np.intp).reshape(-1)
    if idx.size and (idx.min() < 0 or idx.max() >= len(pts)):
        raise ValueError(f"member index out of range for an archive of {len(pts)} entries")
    n_others = len(pts) - 1
    if idx.size == 0 or n_others < 1:
        return np.zeros(idx.size)
    kk = min(k, n_others)
    # Ask for one neighbour more than needed: the entry itself is normally among them (at
    # distance 0) and is dropped by index. When it is not, k+1 entries tie at distance 0 with
    # it, so dropping the last still leaves the k nearest others.
    dist, nbr = cKDTree(pts).query(pts[idx], k=kk + 1)
    dist = dist.reshape(len(idx), kk + 1)
    nbr = nbr.reshape(len(idx), kk + 1)
    out = np.empty(len(idx))
    for row, own in enumerate(idx):
        mask = nbr[row] != own
        if mask.all():
            mask[-1] = False
        out[row] = dist[row][mask].mean()
    return out


def combined_fitness(locomotion: np.ndarray, novelty: np.ndarray) -> np.ndarray:
    """The paper's combined objective: locomotion fitness × novelty (SPEC §7.1).

    Taken as the paper states it: a negative locomotion fitness becomes *more* negative the more
    novel the body is, and any fitness times a novelty of 0 is 0. A failed individual
    (locomotion ``-inf``) stays ``-inf`` whatever its novelty.

    Args:
        locomotion: locomotion fitness (n,).
        novelty: novelty (n,), >= 0.

    Returns:
        Combined fitness (n,).
    """
    loc = np.asarray(locomotion, dtype=float)
    nov = np.asarray(novelty, dtype=float)
    if loc.shape != nov.shape:
        raise ValueError(f"shapes differ: locomotion {loc.shape}, novelty {nov.shape}")
    with np.errstate(invalid="ignore"):
        out = loc * nov
    return np.where(np.isneginf(loc), -np.inf, out)
