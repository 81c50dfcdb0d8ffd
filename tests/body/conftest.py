"""Shared helpers for body tests: an independent box-overlap check (separating axes, numpy)."""

from __future__ import annotations

import itertools

import numpy as np
import pytest

from lamarckctl.body import ALLOWED_FACES, ROTATIONS_DEG, Body, BoxPose, ModuleType, Node, box_poses

B, H, C = ModuleType.BRICK, ModuleType.HINGE, ModuleType.CORE


def sat_overlap(a: BoxPose, b: BoxPose) -> float:
    """Smallest overlap of two oriented boxes over the 15 separating axes (metres).

    Negative when the boxes are apart, 0 when they touch, the penetration depth when they
    overlap. Written from the separating-axis theorem, independent of fcl.
    """
    axes = [a.rot[:, i] for i in range(3)] + [b.rot[:, i] for i in range(3)]
    for i, j in itertools.product(range(3), range(3)):
        c = np.cross(a.rot[:, i], b.rot[:, j])
        n = np.linalg.norm(c)
        if n > 1e-9:
            axes.append(c / n)
    d = b.center - a.center
    best = np.inf
    for axis in axes:
        ra = np.sum(np.abs(a.half * (a.rot.T @ axis)))
        rb = np.sum(np.abs(b.half * (b.rot.T @ axis)))
        best = min(best, ra + rb - abs(float(d @ axis)))
    return float(best)


def adjacent(p: tuple, q: tuple) -> bool:
    """Same module, or parent and child."""
    if len(p) < len(q):
        p, q = q, p
    return p[: len(q)] == q and len(p) - len(q) <= 1


def penetrating_pairs(body: Body, tol: float = 1e-6) -> list[tuple[tuple, tuple, float]]:
    """Every pair of boxes of non-adjacent modules that overlap by more than ``tol``."""
    boxes = box_poses(body)
    out = []
    for a, b in itertools.combinations(boxes, 2):
        if adjacent(a.path, b.path):
            continue
        # Boxes whose bounding spheres are apart cannot overlap; skipping them keeps this fast.
        if np.linalg.norm(a.center - b.center) > np.linalg.norm(a.half) + np.linalg.norm(b.half):
            continue
        depth = sat_overlap(a, b)
        if depth > tol:
            out.append((a.path, b.path, depth))
    return out


def raw_tree(seed: int, depth: int) -> Body:
    """A random tree with no limits at all (bigger and more tangled than the operators make)."""
    rng = np.random.default_rng(seed)

    def grow(mtype: ModuleType, rotation: int, left: int) -> Node:
        kids = []
        if left > 0:
            for face in ALLOWED_FACES[mtype]:
                if rng.random() < 0.7:
                    child_type = B if rng.random() < 0.5 else H
                    rot = ROTATIONS_DEG[int(rng.integers(8))]
                    kids.append((face, grow(child_type, rot, left - 1)))
        return Node(mtype, rotation, tuple(kids))

    return Body(grow(C, 0, depth - 1))


@pytest.fixture
def no_penetration():
    """A checker: asserts that a body has no penetrating pair of non-adjacent boxes."""

    def check(body: Body) -> None:
        pairs = penetrating_pairs(body)
        assert pairs == [], f"penetrating pairs in {body.to_json()}: {pairs}"

    return check
