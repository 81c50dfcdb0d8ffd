"""Bad input at the extremes, command by command: one line, the right exit code, nothing changed.

Every case runs against the same finished tiny store and asserts the exit code (2: what was
typed is wrong), a single ``error: ...`` line on stderr naming the problem, nothing on stdout,
no traceback, and a store whose bytes did not change. Files a case needs are made once; ``{x}``
in an argument is the path of file ``x``.
"""

from __future__ import annotations

import hashlib
import json
import sqlite3
from pathlib import Path

import pytest

from lamarckctl.cli.main import app

BIG = str(2**63)  # one past SQLite's largest integer
HUGE = "9" * 5000  # beyond Python's int-to-text limit as well


def _chain(levels: int) -> str:
    """A body JSON text: a chain of bricks ``levels`` deep, built without recursion."""
    text = '{"type": "brick", "rotation": 0}'
    for _ in range(levels - 2):
        text = '{"type": "brick", "rotation": 0, "children": [{"face": "FRONT", ' + text[1:] + "]}"
    return '{"type": "core", "children": [{"face": "FRONT", ' + text[1:] + "]}"


def _bush(n: int) -> str:
    """A body JSON text of ``n`` bricks below a core, 3 levels deep (wide, not deep)."""
    leaf = {"face": "FRONT", "type": "brick", "rotation": 0}
    mid = [
        {"face": f, "type": "brick", "rotation": 0, "children": [dict(leaf) for _ in range(1)]}
        for f in ("FRONT", "LEFT", "RIGHT", "TOP", "BOTTOM")
    ]
    kids = [{"face": "FRONT", "type": "brick", "rotation": 0, "children": mid}] * (n // 11 + 1)
    # Faces repeat across objects, so the body is malformed too: the size check comes first.
    return json.dumps({"type": "core", "children": kids})


@pytest.fixture(scope="module")
def files(tmp_path_factory, tiny_toml) -> dict[str, Path]:
    d = tmp_path_factory.mktemp("bad")
    tiny = tiny_toml.read_text()
    texts = {
        "deep.json": _chain(2000),
        "brackets.json": "[" * 5000 + "]" * 5000,
        "long-rotation.json": '{"type": "core", "children": [{"face": "FRONT", "type": "brick", '
        f'"rotation": {HUGE}}}]}}',
        "wide.json": _bush(400),
        "gecko.json": None,  # written below from the example
        "bool.toml": "[evolution]\nmu = true\n",
        "float.toml": "[evolution]\ngenerations = 1.5\n",
        "flag.toml": "[episode]\njoint_velocity_inputs = 1\n",
        "inf.toml": "[learning]\nsigma0 = inf\n",
        "count.toml": "[evolution]\ngenerations = 1000000000000000000000000000000\n",
        "budget.toml": "[learning]\nbudget = 99999999999\n",
        "depth.toml": "[body]\ninit_depths = [2, 3, 500]\n",
        "5.toml": tiny,
        "config-out.toml": "# exists\n",
        "exists.xml": "<mujoco/>\n",
        "exists.png": "not an image\n",
        "a-file": "a file, not a directory\n",
    }
    for name, text in texts.items():
        if text is not None:
            (d / name).write_text(text, encoding="utf-8")
    (d / "latin1.toml").write_bytes("# réglages\n[evolution]\ngenerations = 3\n".encode("latin-1"))
    (d / "latin1.json").write_bytes('{"type": "core", "x": "é"}'.encode("latin-1"))
    (d / "nul.json").write_bytes(b"\0" * 1_500_000)
    from lamarckctl.body import example

    (d / "gecko.json").write_text(example("gecko").to_json(), encoding="utf-8")
    for sub, names in {
        "export-out": ["tiny/experiment.csv"],  # an experiment's export has its own folder
        "plot-out": ["fitness.png"],
        "report-out": ["index.html"],
    }.items():
        (d / sub).mkdir()
        for n in names:
            (d / sub / n).parent.mkdir(exist_ok=True)
            (d / sub / n).write_text("old\n")
    return {p.name: p for p in d.iterdir()}


def _expand(args: list[str], files: dict[str, Path]) -> list[str]:
    out = []
    for a in args:
        for name, path in files.items():
            a = a.replace("{" + name + "}", str(path))
        out.append(a)
    return out


def _digest(db: Path) -> str:
    h = hashlib.sha256()
    for p in (db, db.with_name(db.name + "-wal")):
        if p.exists():
            h.update(p.read_bytes())
    return h.hexdigest()


# (id, arguments after --db DB, expected fragment of the one error line). Exit code 2 for all.
CASES: list[tuple[str, list[str], str]] = [
    # -- integers beyond SQLite's 64-bit range, as seeds and ids -------------------------------
    ("seed-64bit", ["run", "--inheritance", "darwin", "--seed", BIG], "--seed: must be 0..9223"),
    ("seed-dry-run", ["run", "--inheritance", "darwin", "--seed", BIG, "--dry-run"], "--seed:"),
    (
        "seeds-64bit",
        ["run", "--inheritance", "darwin", "--seeds", f"1,{BIG}", "--dry-run"],
        "seeds must be 0..9223372036854775807",
    ),
    ("seed-huge", ["run", "--inheritance", "darwin", "--seed", HUGE], "--seed:"),
    ("seed-negative", ["run", "--inheritance", "darwin", "--seed", "-1"], "got -1"),
    ("individual-64bit", ["inspect", "individual", BIG], "ID: must be 1..9223372036854775807"),
    ("run-64bit", ["inspect", "run", BIG], "RUN: must be 1.."),
    ("resume-64bit", ["resume", "--run", BIG], "--run: must be 1.."),
    ("best-64bit", ["inspect", "best", "--run", BIG], "--run: must be 1.."),
    ("render-64bit", ["render", BIG], "ID: must be 1.."),
    ("mjcf-64bit", ["body", "mjcf", "--individual", BIG], "--individual: must be 1.."),
    ("lineage-zero", ["inspect", "lineage", "0"], "ID: must be 1.."),
    ("experiment-64bit", ["inspect", "runs", "-e", "9" * 30], "no experiment"),
    ("param-64bit", ["query", "SELECT :x", "-p", f"x={BIG}"], "outside SQLite's integer range"),
    ("learn-seed", ["learn", "gecko", "--seed", BIG], "--seed: must be 0.."),
    ("random-seed", ["body", "random", "--seed", BIG], "--seed: must be 0.."),
    # -- deep, wide and long body JSON ---------------------------------------------------------
    ("body-deep", ["body", "show", "{deep.json}"], "nested deeper than 100 levels"),
    ("body-brackets", ["body", "show", "{brackets.json}"], "nested deeper than 100 levels"),
    ("body-distance-deep", ["body", "distance", "{deep.json}", "{gecko.json}"], "nested deeper"),
    ("learn-deep", ["learn", "{deep.json}"], "nested deeper than 100 levels"),
    ("body-rotation-digits", ["body", "show", "{long-rotation.json}"], "a number of 5000 digits"),
    ("body-wide", ["body", "show", "{wide.json}"], "more than 250 modules"),
    ("body-too-long", ["body", "show", "{nul.json}"], "longer than 1000000 characters"),
    # -- text that is not UTF-8 ----------------------------------------------------------------
    ("config-latin1", ["init", "--config", "{latin1.toml}"], "not UTF-8 text (byte 0xe9"),
    (
        "run-config-latin1",
        ["run", "--inheritance", "darwin", "--config", "{latin1.toml}"],
        "not UTF-8",
    ),
    ("body-latin1", ["body", "show", "{latin1.json}"], "not UTF-8 text"),
    ("config-missing", ["init", "--config", "{a-file}.missing"], "no such file"),
    # -- sizes without an upper bound ------------------------------------------------------------
    ("random-depth", ["body", "random", "--depth", "500"], "--depth: must be 1..12 levels"),
    ("random-depth-zero", ["body", "random", "--depth", "0"], "--depth: must be 1..12 levels"),
    (
        "seeds-range",
        ["run", "--inheritance", "darwin", "--seeds", "0-100000000", "--dry-run"],
        "more than 1000 seeds",
    ),
    (
        "seeds-ranges",
        ["run", "--conditions", "all", "--seeds", "0-600,1000-1600", "--dry-run"],
        "more than 1000 seeds",
    ),
    ("init-depths", ["init", "--config", "{depth.toml}"], "init_depths: every depth must be 1..12"),
    (
        "run-init-depths",
        ["run", "--inheritance", "darwin", "--config", "{depth.toml}"],
        "every depth must be 1..12",
    ),
    ("dpi-zero", ["plot", "fitness", "--dpi", "0"], "--dpi: must be 20..600"),
    ("dpi-huge", ["plot", "all", "--dpi", "100000"], "--dpi: must be 20..600"),
    ("report-dpi", ["report", "--dpi", "-3"], "--dpi: must be 20..600"),
    ("render-width", ["render", "1", "--width", "100000"], "--width: must be 16..4096 pixels"),
    ("render-fps", ["render", "1", "--video", "v.gif", "--fps", "1e9"], "--fps: must be above 0"),
    ("render-seconds", ["render", "1", "--video", "v.gif", "--seconds", "inf"], "--seconds:"),
    ("lineage-depth", ["inspect", "lineage", "1", "--depth", "100000"], "--depth: must be 1..200"),
    ("workers", ["run", "--inheritance", "darwin", "--workers", "100000"], "--workers: must be 1"),
    ("workers-zero", ["resume", "--workers", "0"], "--workers: must be 1..256"),
    ("threads", ["learn", "gecko", "--threads", "100000"], "--threads: must be 1..256"),
    ("learn-budget-big", ["learn", "gecko", "--budget", "99999999999"], "--budget: must be <= "),
    ("learn-steps-big", ["learn", "gecko", "--active-steps", BIG], "--active-steps: must be <="),
    (
        "cluster-local",
        ["run", "--inheritance", "darwin", "--cluster", "local:100000"],
        "local:N needs a worker count N of 1..256",
    ),
    # -- empty lists and names -------------------------------------------------------------------
    ("seeds-empty", ["run", "--inheritance", "darwin", "--seeds", ""], "--seeds: empty"),
    ("seeds-blank", ["run", "--inheritance", "darwin", "--seeds", " "], "--seeds: empty"),
    (
        "seeds-comma",
        ["run", "--inheritance", "darwin", "--seeds", ",", "--dry-run"],
        "'' is not a seed",
    ),
    ("conditions-empty", ["run", "--conditions", ""], "--conditions: empty"),
    ("preset-empty", ["run", "--inheritance", "darwin", "--preset", ""], "--preset: empty"),
    ("tables-empty", ["export", "--tables", ""], "--tables: empty"),
    ("tables-gap", ["export", "--tables", "run,,individual"], "--tables: an empty table name"),
    ("experiment-empty", ["inspect", "runs", "-e", ""], "--experiment: empty"),
    ("name-empty", ["init", "--preset", "test", "--name", ""], "--name: empty"),
    ("name-digits", ["init", "--preset", "test", "--name", "5"], "is all digits"),
    (
        "name-digits-stem",
        ["init", "--config", "{5.toml}"],
        "all digits, which --experiment reads as an id; give it a letter (it comes from the",
    ),
    ("name-control", ["init", "--preset", "test", "--name", "a\nb"], "control characters"),
    ("name-long", ["init", "--preset", "test", "--name", "x" * 101], "at most 100 characters"),
    ("body-file-empty", ["body", "show", ""], "FILE: empty"),
    # -- strict types and counts in configs and options -------------------------------------------
    (
        "config-bool",
        ["init", "--config", "{bool.toml}"],
        "evolution.mu: must be an integer, got true",
    ),
    (
        "config-float",
        ["init", "--config", "{float.toml}"],
        "generations: must be an integer, got 1.5",
    ),
    ("config-flag", ["init", "--config", "{flag.toml}"], "must be true or false, got 1"),
    ("config-inf", ["init", "--config", "{inf.toml}"], "sigma0: must be a finite number, got inf"),
    ("config-count", ["init", "--config", "{count.toml}"], "generations: must be <= 100000"),
    ("config-budget", ["init", "--config", "{budget.toml}"], "budget: must be <= 10000000"),
    ("learn-budget-zero", ["learn", "gecko", "--budget", "0"], "--budget: must be > 0, got 0"),
    ("learn-budget-popsize", ["learn", "gecko", "--budget", "8"], "--budget: must be >= popsize"),
    ("learn-sigma-nan", ["learn", "gecko", "--sigma0", "nan"], "--sigma0: must be a finite"),
    # -- output that exists, or a directory that is a file ----------------------------------------
    (
        "export-exists",
        ["export", "-o", "{export-out}"],
        "experiment.csv exists already; give --force to write over it",
    ),
    (
        "plot-exists",
        ["plot", "fitness", "-o", "{plot-out}"],
        "fitness.png exists already; give --force",
    ),
    (
        "report-exists",
        ["report", "-o", "{report-out}"],
        "index.html exists already; give --force to write over it",
    ),
    (
        "write-config-exists",
        ["init", "--write-config", "{config-out.toml}"],
        "exists; give --force",
    ),
    ("mjcf-exists", ["body", "mjcf", "{gecko.json}", "-o", "{exists.xml}"], "exists; give --force"),
    ("render-exists", ["render", "1", "-o", "{exists.png}"], "exists; give --force"),
    ("export-into-file", ["export", "-o", "{a-file}"], "is a file; give a directory"),
    (
        "mjcf-under-file",
        ["body", "mjcf", "{gecko.json}", "-o", "{a-file}/g.xml"],
        "is a file, not a directory",
    ),
    ("render-under-file", ["render", "1", "-o", "{a-file}/x/r.png"], "is a file, not a directory"),
    # -- unknown names and ids, and SQL: what was typed is wrong, so exit 2 ------------------------
    ("experiment-unknown", ["inspect", "runs", "-e", "nope"], "no experiment 'nope'"),
    ("experiment-unknown-id", ["stats", "summary", "-e", "77"], "no experiment '77'"),
    ("run-unknown", ["inspect", "run", "999"], "no run with id 999"),
    ("individual-unknown", ["render", "999999", "-o", "x.png"], "no individual with id 999999"),
    (
        "condition-unknown",
        ["stats", "welch", "--a", "lamarck,fast", "--b", "darwin,novelty"],
        "is not a condition",
    ),
    ("sql-syntax", ["query", "SELEC 1"], 'query: near "SELEC": syntax error'),
    ("sql-table", ["query", "SELECT * FROM nothing_here"], "no such table"),
    ("sql-write", ["query", "DELETE FROM run"], "queries are read-only"),
    ("sql-param", ["query", "SELECT :x"], "parameters do not match"),
    ("param-malformed", ["query", "SELECT 1", "-p", "x"], "expected name=value"),
    (
        "same-condition",
        ["stats", "welch", "--a", "darwin,novelty", "--b", "darwin,novelty"],
        "--a and --b are the same condition",
    ),
    (
        "same-group",
        ["stats", "mannwhitney", "--a", "darwin,novelty:more", "--b", "darwin,novelty:more"],
        "--a and --b are the same group",
    ),
    (
        "same-pair",
        ["stats", "paired", "--a", "lamarck,novelty", "--b", "lamarck,novelty"],
        "--a and --b are the same condition",
    ),
    ("power-n", ["stats", "power", "--n", BIG], "--n must be at most 10000000 runs"),
    # -- Typer's own usage errors, as one line --------------------------------------------------
    ("no-such-option", ["run", "--bogus"], "no such option: --bogus; see `lamarckctl run --help`"),
    ("no-such-command", ["launch"], "no such command 'launch'"),
    ("missing-argument", ["body", "distance"], "missing argument 'A'"),
    ("not-an-integer", ["inspect", "run", "x"], "RUN: input should be a valid integer"),
    ("not-a-number", ["render", "1", "--fps", "fast"], "--fps:"),
    ("option-needs-value", ["run", "--seed"], "option '--seed' requires an argument"),
    ("root-option", ["--bogus", "inspect", "runs"], "no such option: --bogus"),
]


@pytest.mark.parametrize(("args", "fragment"), [c[1:] for c in CASES], ids=[c[0] for c in CASES])
def test_bad_input_is_one_line_exit_2_and_changes_nothing(
    runner, finished_store, files, tmp_path, monkeypatch, args, fragment
):
    monkeypatch.chdir(tmp_path)  # outputs with relative names land here, if anywhere
    before = _digest(finished_store)
    res = runner.invoke(app, ["--db", str(finished_store), *_expand(args, files)])
    assert res.exit_code == 2, res.output
    assert res.stdout == ""
    lines = res.stderr.splitlines()
    assert len(lines) == 1, lines
    assert lines[0].startswith("error: ") and fragment in lines[0], lines[0]
    assert "Traceback" not in res.stderr and isinstance(res.exception, SystemExit)
    assert _digest(finished_store) == before
    assert list(tmp_path.iterdir()) == []  # nothing written either


def test_every_kind_of_the_issue_has_more_than_one_case():
    kinds = {
        "64bit": ("seed-64bit", "seeds-64bit", "individual-64bit", "param-64bit"),
        "deep JSON": ("body-deep", "body-brackets", "learn-deep", "body-rotation-digits"),
        "not UTF-8": ("config-latin1", "run-config-latin1", "body-latin1"),
        "unbounded sizes": ("random-depth", "seeds-range", "init-depths", "dpi-huge", "power-n"),
        "output": ("export-exists", "mjcf-exists", "render-exists", "render-under-file"),
        "empty lists": ("seeds-empty", "seeds-blank", "conditions-empty", "tables-empty"),
        "strict config": ("config-bool", "config-float", "learn-budget-zero", "config-count"),
        "names": ("name-digits", "name-digits-stem", "name-empty", "experiment-empty"),
        "exit codes": ("experiment-unknown", "condition-unknown", "sql-syntax", "param-malformed"),
        "usage errors": ("no-such-option", "missing-argument", "not-an-integer"),
        "same groups": ("same-condition", "same-group", "same-pair"),
    }
    ids = {c[0] for c in CASES}
    assert len(ids) == len(CASES)
    for kind, names in kinds.items():
        assert set(names) <= ids, kind


# -- what the rules allow ----------------------------------------------------------------------
def test_outputs_get_their_directories_and_force_writes_over(runner, files, tmp_path):
    target = tmp_path / "new" / "deeper" / "gecko.xml"
    res = runner.invoke(app, ["body", "mjcf", str(files["gecko.json"]), "-o", str(target)])
    assert res.exit_code == 0, res.output
    assert target.read_text().startswith("<mujoco")
    again = runner.invoke(app, ["body", "mjcf", str(files["gecko.json"]), "-o", str(target)])
    assert again.exit_code == 2 and "exists; give --force" in again.stderr
    forced = runner.invoke(
        app, ["body", "mjcf", str(files["gecko.json"]), "-o", str(target), "--force"]
    )
    assert forced.exit_code == 0, forced.output


def test_export_with_force_writes_over_and_without_creates_new_directories(
    runner, finished_store, tmp_path
):
    db = ["--db", str(finished_store)]
    out = tmp_path / "a" / "b"
    assert runner.invoke(app, [*db, "export", "-o", str(out)]).exit_code == 0
    assert (out / "tiny" / "run.csv").exists()
    assert runner.invoke(app, [*db, "export", "-o", str(out)]).exit_code == 2
    assert runner.invoke(app, [*db, "export", "-o", str(out), "--force"]).exit_code == 0


def test_a_digit_named_experiment_of_an_older_store_is_found_by_name(
    runner, finished_store, tmp_path
):
    db = tmp_path / "old.db"
    db.write_bytes(finished_store.read_bytes())
    con = sqlite3.connect(db)
    con.execute("UPDATE experiment SET name = '77'")  # as an older lamarckctl allowed
    con.commit()
    con.close()
    res = runner.invoke(app, ["--db", str(db), "inspect", "runs", "-e", "77", "--json"])
    assert res.exit_code == 0, res.output
    assert len(json.loads(res.stdout)) == 1
    by_id = runner.invoke(app, ["--db", str(db), "inspect", "runs", "-e", "1", "--json"])
    runs = [r["run"] for r in json.loads(res.stdout)]
    assert [r["run"] for r in json.loads(by_id.stdout)] == runs


def test_run_shows_the_generation_as_inspect_runs_does(runner, finished_store):
    args = ["--db", str(finished_store), "run", "--inheritance", "darwin", "--seed", "1"]
    res = runner.invoke(app, args)
    assert res.exit_code == 0, res.output
    assert "2/2" in res.stdout
    (row,) = json.loads(runner.invoke(app, [*args, "--json"]).stdout)
    assert (row["generation"], row["generations"]) == (2, 2)


def test_the_left_out_note_does_not_suggest_the_flag_that_was_given(
    runner, finished_store, tmp_path
):
    from lamarckctl.store.api import Store

    db = tmp_path / "unfinished.db"
    db.write_bytes(finished_store.read_bytes())
    with Store.open(db) as st:
        st.create_run(st.list_experiments()[0].id, "lamarck", False, 9)  # never started
    plain = runner.invoke(app, ["--db", str(db), "stats", "summary"])
    assert "--include-unfinished analyses them" in plain.stderr
    given = runner.invoke(app, ["--db", str(db), "stats", "summary", "--include-unfinished"])
    assert "1 run without a committed generation is left out" in given.stderr
    assert "--include-unfinished" not in given.stderr


def test_every_table_has_one_style(runner, finished_store):
    db = ["--db", str(finished_store)]
    outputs = [
        runner.invoke(app, [*db, "inspect", "runs"]).stdout,
        runner.invoke(app, [*db, "inspect", "best"]).stdout,
        runner.invoke(app, [*db, "query", "SELECT id, seed FROM run"]).stdout,
        runner.invoke(app, [*db, "stats", "summary"]).stdout,
    ]
    for text in outputs:
        lines = text.splitlines()
        assert not any(ch in text for ch in "│┃┏┗╭"), text  # no borders
        rules = [i for i, ln in enumerate(lines) if ln.strip() and set(ln.strip()) <= {"─", " "}]
        assert len(rules) == 1, text  # one rule, under the header
