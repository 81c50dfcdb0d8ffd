"""The lineage and generation_stats views on the hand-built family of ``store_family``."""

from __future__ import annotations

import pytest
from store_family import POPULATIONS, TREE, build_family

from lamarckctl.store import Store

# Every (child, ancestor, shortest depth) of the family, worked out by hand from its tree.
EXPECTED_LINEAGE = {
    ("E", "B", 1),
    ("F", "A", 1),
    ("F", "B", 1),
    ("G", "A", 1),
    ("H", "E", 1),
    ("H", "F", 1),
    ("H", "A", 2),
    ("H", "B", 2),  # through E and through F: one row, depth 2
    ("I", "E", 1),
    ("I", "B", 2),
    ("J", "F", 1),  # F is parent A and parent B: one row
    ("J", "A", 2),
    ("J", "B", 2),
}


def _names(ids: dict[str, int]) -> dict[int, str]:
    return {v: k for k, v in ids.items()}


def test_lineage_view_lists_every_ancestor_once_at_its_shortest_depth(store: Store) -> None:
    fam = build_family(store)
    for run in fam.run_ids:
        ids = fam.ids[run]
        name = _names(ids)
        res = store.query(
            "SELECT l.child, l.ancestor, l.depth FROM lineage AS l "
            "JOIN individual AS i ON i.id = l.child WHERE i.run_id = :run",
            {"run": run},
        )
        assert res.columns == ("child", "ancestor", "depth")
        got = {(name[c], name[a], d) for c, a, d in res.rows}
        assert got == EXPECTED_LINEAGE
        assert len(res.rows) == len(EXPECTED_LINEAGE)  # no duplicates


def test_lineage_never_crosses_runs_and_the_initial_population_has_no_ancestors(
    store: Store,
) -> None:
    fam = build_family(store)
    crossing = store.query(
        "SELECT count(*) FROM lineage AS l JOIN individual AS c ON c.id = l.child "
        "JOIN individual AS a ON a.id = l.ancestor WHERE a.run_id != c.run_id"
    )
    assert crossing.rows == ((0,),)
    init = [fam.ids[fam.run_ids[0]][n] for n in "ABCD"]
    res = store.query(f"SELECT count(*) FROM lineage WHERE child IN ({','.join('?' * 4)})", init)
    assert res.rows == ((0,),)


def test_lineage_method_matches_the_view(store: Store) -> None:
    fam = build_family(store)
    run = fam.run_ids[1]
    for name, iid in fam.ids[run].items():
        view = store.query(
            "SELECT ancestor, depth FROM lineage WHERE child = :c ORDER BY depth, ancestor",
            {"c": iid},
        ).rows
        assert tuple((e.ancestor_id, e.depth) for e in store.lineage(iid)) == view, name


def test_generation_stats_view(store: Store) -> None:
    fam = build_family(store)
    lam, dar = fam.run_ids
    rows = store.query(
        "SELECT run_id, generation, size, mean_fitness, max_fitness, mean_parent_distance "
        "FROM generation_stats ORDER BY run_id, generation"
    ).rows
    assert [(r[0], r[1], r[2]) for r in rows] == [(lam, 0, 4), (lam, 1, 4), (lam, 2, 4)] + [
        (dar, 0, 4),
        (dar, 1, 4),
        (dar, 2, 4),
    ]
    for run, offset in ((lam, 0.0), (dar, 0.25)):
        for r in (r for r in rows if r[0] == run):
            members = POPULATIONS[r[1]]
            fits = [TREE[m][3] - offset if m != "D" else 0.0 for m in members]
            assert r[3] == pytest.approx(sum(fits) / len(fits))
            assert r[4] == pytest.approx(max(fits))
            donors = [
                dd
                for n, (g, _o, links, _f) in TREE.items()
                if g == r[1]
                for (_p, _r, donor, _t, dd) in links
                if donor
            ]
            if donors:
                assert r[5] == pytest.approx(sum(donors) / len(donors))
            else:
                assert r[5] is None
