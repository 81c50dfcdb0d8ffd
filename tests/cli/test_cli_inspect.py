"""``lamarckctl inspect``: every view, as a table and as JSON."""

from __future__ import annotations

import json

from lamarckctl.body.tree import Body
from lamarckctl.cli.main import app


def _json(runner, db, *args):
    res = runner.invoke(app, ["--db", str(db), "inspect", *args, "--json"])
    assert res.exit_code == 0, res.output
    return json.loads(res.stdout)


def test_inspect_runs(runner, finished_store):
    (row,) = _json(runner, finished_store, "runs")
    assert row["condition"] == "darwin,no-novelty" and row["seed"] == 1
    assert row["generation"] == row["generations"] == 2
    table = runner.invoke(app, ["--db", str(finished_store), "inspect", "runs"])
    assert "darwin,no-novelty" in table.stdout and "2/2" in table.stdout


def test_inspect_run_has_one_row_per_generation(runner, finished_store):
    data = _json(runner, finished_store, "run", "1")
    assert [g["generation"] for g in data["generations"]] == [0, 1, 2]
    assert all(g["size"] == 4 for g in data["generations"])
    assert data["generations"][0]["mean_parent_distance"] is None


def test_inspect_individual_shows_parents_and_novelty_history(runner, finished_store):
    best = _json(runner, finished_store, "run", "1")["generations"][-1]["best_individual"]
    info = _json(runner, finished_store, "individual", str(best))
    assert info["id"] == best and set(info["descriptors"]) >= {"branching", "symmetry"}
    assert info["novelty_history"][-1]["generation"] == 2
    child = _json(runner, finished_store, "individual", "5")  # the first offspring
    assert child["origin"] == "mutation" and child["parents"][0]["donor"] is True
    res = runner.invoke(
        app, ["--db", str(finished_store), "inspect", "individual", "5", "--genotype"]
    )
    assert Body.from_dict(json.loads(res.stdout)).n_modules == child["modules"]


def test_inspect_individual_says_how_its_covariances_are_kept(runner, finished_store):
    info = _json(runner, finished_store, "individual", "5")
    start, final = info["cma"]
    assert (start["phase"], start["codec"], start["stored_bytes"], start["error"]) == (
        "start",
        "identity",
        0,
        0.0,
    )
    assert final["phase"] == "final" and final["codec"] == "lowrank-f32" and final["kept"]
    assert 0 < final["error"] < 1e-11 and final["stored_bytes"] > 0
    res = runner.invoke(app, ["--db", str(finished_store), "inspect", "individual", "5"])
    assert "cma start   σ 0.5 after 0 CMA generations, C = I, rebuilt (nothing stored)" in (
        res.stdout
    )
    assert "C as lowrank-f32" in res.stdout


def test_inspect_lineage_reaches_the_initial_population(runner, finished_store):
    tree = _json(runner, finished_store, "lineage", "9")  # born in generation 2
    assert tree["generation"] == 2
    node = tree
    while node["parents"]:
        node = node["parents"][0]
    assert node["generation"] == 0 and node["origin"] == "init"
    res = runner.invoke(app, ["--db", str(finished_store), "inspect", "lineage", "9"])
    assert res.exit_code == 0 and "init" in res.stdout


def test_inspect_best(runner, finished_store):
    (row,) = _json(runner, finished_store, "best")
    assert row["run"] == 1 and row["fitness"] is not None
    res = runner.invoke(app, ["--db", str(finished_store), "inspect", "individual", "999"])
    assert res.exit_code == 2 and "no individual" in res.stderr.lower()


def test_the_best_is_a_learned_individual_never_a_non_viable_body(runner, store_truth, tmp_path):
    # The case of the issue: every learned body of run 1 scored below 0, and a non-viable body
    # (fitness 0 recorded, never simulated) was listed as the run's best.
    import shutil
    import sqlite3

    path = tmp_path / "s.db"
    shutil.copy(store_truth.path, path)
    con = sqlite3.connect(path)
    con.execute("UPDATE individual SET fitness = -1.0 - abs(fitness) WHERE status = 'ok'")
    con.commit()
    best_id, best_fitness = con.execute(
        "SELECT id, fitness FROM individual WHERE run_id = 1 AND status = 'ok' "
        "ORDER BY fitness DESC, id LIMIT 1"
    ).fetchone()
    zero = con.execute(
        "SELECT MIN(id) FROM individual WHERE run_id = 1 AND status = 'nonviable'"
    ).fetchone()[0]
    con.close()
    assert zero is not None
    rows = {r["run"]: r for r in _json(runner, path, "best")}
    assert rows[1]["individual"] == best_id and rows[1]["fitness"] == best_fitness
    assert all(r["viable"] and r["status"] == "ok" for r in rows.values())
    # The SQL recipe #1 of docs/queries.md gives the same answer.
    from pathlib import Path

    doc = (Path(__file__).resolve().parents[2] / "docs" / "queries.md").read_text()
    recipe = doc.split("## 1.")[1].split("```sql\n")[1].split("```")[0]
    res = runner.invoke(app, ["--db", str(path), "query", recipe, "--json"])
    by_run = {r["run"]: r["individual"] for r in json.loads(res.stdout)}
    assert by_run == {run: r["individual"] for run, r in rows.items()}
    # --include-nonviable ranks by the recorded number, and says which are not viable.
    plain = {r["run"]: r for r in _json(runner, path, "best", "--include-nonviable")}
    assert plain[1]["individual"] == zero and plain[1]["fitness"] == 0.0
    assert plain[1]["viable"] is False
    table = runner.invoke(app, ["--db", str(path), "inspect", "best", "--include-nonviable"])
    assert "viable" in table.stdout.splitlines()[0] and " no " in table.stdout
