"""Morphological novelty against the run's archive, and combined fitness (SPEC §7.1).

The archive holds one descriptor vector (8 values in [0, 1], SPEC §8) for every individual ever
evaluated in the run. An individual's novelty is the Euclidean distance to its nearest *other*
entry (the mean over the k nearest for k > 1). "Other" means another entry, not another value:
an exact clone of an archived body is a different entry at distance 0 and scores 0. Novelty is
recomputed every generation for every candidate, parents included, because the archive grows.

The authors' code (SPEC §12.1, ``novelty.archive = "distinct"``) de-duplicates the archive: an
individual's novelty is the distance to its nearest *distinct* descriptor vector (a clone of an
archived body is not at distance 0; it scores as the body it copies would), and 1.0 when the
archive holds no descriptor other than its own. (Scoring only the offspring, with parents
keeping their birth scores, is :func:`~lamarckctl.evolve.generation.close_generation`'s.)
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
from scipy.spatial import cKDTree

__all__ = ["novelty_scores", "combined_fitness", "ARCHIVE_RULES", "NO_DISTINCT_NOVELTY"]

#: How the archive is read: every entry (SPEC §7.1) or its distinct descriptors (SPEC §12.1).
ARCHIVE_RULES: tuple[str, ...] = ("entries", "distinct")
#: The authors' novelty of a body when the archive holds no other descriptor than its own.
NO_DISTINCT_NOVELTY = 1.0


def novelty_scores(
    archive: np.ndarray, members: Sequence[int], k: int = 1, rule: str = "entries"
) -> np.ndarray:
    """Novelty of some archive entries against the whole archive.

    Args:
        archive: descriptor vectors (m, d), one row per individual of the run.
        members: row indices into ``archive`` of the individuals to score (each scores against
            every row but its own).
        k: number of nearest other entries averaged.
        rule: ``entries`` (SPEC §7.1) or ``distinct`` (the authors' code: the k nearest
            descriptor vectors other than the member's own value, each counted once).

    Returns:
        Novelty (len(members),), float64. ``entries``: an individual alone in the archive
        scores 0; with fewer than k others it averages over those there are. ``distinct``:
        1.0 when no other descriptor exists, else the mean over the (at most k) nearest.
    """
    if rule not in ARCHIVE_RULES:
        raise ValueError(f"rule must be one of {', '.join(ARCHIVE_RULES)}, got {rule!r}")
    if rule == "distinct":
        return _distinct_scores(np.asarray(archive, dtype=float), members, k)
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


def _distinct_scores(pts: np.ndarray, members: Sequence[int], k: int) -> np.ndarray:
    """Novelty against the archive's distinct descriptor vectors (SPEC §12.1)."""
    if pts.ndim != 2:
        raise ValueError(f"archive must be 2-D (entries, descriptors), got shape {pts.shape}")
    if k < 1:
        raise ValueError(f"k must be at least 1, got {k}")
    idx = np.asarray(members, dtype=np.intp).reshape(-1)
    if idx.size and (idx.min() < 0 or idx.max() >= len(pts)):
        raise ValueError(f"member index out of range for an archive of {len(pts)} entries")
    out = np.full(idx.size, NO_DISTINCT_NOVELTY)
    unique = np.unique(pts, axis=0) if len(pts) else pts
    if idx.size == 0 or len(unique) < 2:
        return out
    kk = min(k, len(unique) - 1)
    # Each member's own value is one of the unique rows (at distance 0); the others are at
    # distances > 0, so dropping the zero leaves the kk nearest distinct ones.
    dist, _ = cKDTree(unique).query(pts[idx], k=kk + 1)
    dist = dist.reshape(len(idx), kk + 1)
    for row in range(len(idx)):
        others = dist[row][dist[row] > 0.0][:kk]
        if others.size:
            out[row] = others.mean()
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
