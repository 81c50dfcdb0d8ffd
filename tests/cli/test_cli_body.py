"""``lamarckctl body ...``: output on good input, one-line errors and exit code 2 on bad input."""

from __future__ import annotations

import json

import pytest
from typer.testing import CliRunner

from lamarckctl.body import EXAMPLE_NAMES, Body, example, random_tree, tree_edit_distance
from lamarckctl.cli.main import app
from lamarckctl.seeding import Purpose, rng_for

runner = CliRunner()


def run(*args: str, stdin: str | None = None):
    return runner.invoke(app, ["body", *args], input=stdin)


def assert_one_line_error(result, fragment: str, code: int = 2) -> None:
    assert result.exit_code == code, result.output
    assert result.stdout == ""
    lines = result.stderr.strip().splitlines()
    assert len(lines) == 1, result.stderr
    assert lines[0].startswith("error: ")
    assert fragment in lines[0]
    assert "Traceback" not in result.stderr


@pytest.fixture
def gecko_file(tmp_path):
    path = tmp_path / "gecko.json"
    path.write_text(example("gecko").to_json(indent=2))
    return path


def test_random_prints_the_body_of_the_seeded_stream():
    result = run("random", "--depth", "4", "--seed", "7")
    assert result.exit_code == 0
    expected = random_tree(4, rng_for(7, 0, 0, Purpose.BODY_CLI))
    assert Body.from_json(result.stdout) == expected
    assert run("random", "--depth", "4", "--seed", "7").stdout == result.stdout
    assert run("random", "--depth", "4", "--seed", "8").stdout != result.stdout


@pytest.mark.parametrize("name", EXAMPLE_NAMES)
def test_example_prints_the_reference_body(name):
    result = run("example", name)
    assert result.exit_code == 0
    assert Body.from_json(result.stdout) == example(name)


def test_show_json_reports_counts_parameters_and_descriptors(gecko_file):
    result = run("show", str(gecko_file), "--json")
    assert result.exit_code == 0
    info = json.loads(result.stdout)
    assert info["modules"] == 13
    assert info["hinges"] == 6
    assert info["viable"] is True
    assert info["parameters"] == 1392 + 65 * 6
    assert info["within_limits"] is True
    assert info["collisions"] == []
    assert list(info["descriptors"]) == [
        "branching",
        "coverage",
        "joints",
        "length_of_limbs",
        "limbs",
        "proportion",
        "size",
        "symmetry",
    ]  # sorted keys in the JSON
    assert info["descriptors"]["coverage"] == pytest.approx(0.52)
    assert info["hinge_order"][0] == "core_B"


def test_show_reads_stdin_and_prints_tables():
    result = run("show", "-", stdin=example("spider").to_json())
    assert result.exit_code == 0
    for text in ("modules", "17", "viable", "1912", "within limits", "symmetry", "core_R_F_F"):
        assert text in result.stdout


def test_show_reports_a_body_outside_the_limits_instead_of_refusing_it():
    # The third brick bends back into the core: valid JSON, valid tree, but colliding.
    colliding = {
        "type": "core",
        "children": [
            {
                "face": "FRONT",
                "type": "brick",
                "rotation": 0,
                "children": [
                    {
                        "face": "RIGHT",
                        "type": "brick",
                        "rotation": 0,
                        "children": [{"face": "RIGHT", "type": "brick", "rotation": 0}],
                    }
                ],
            }
        ],
    }
    result = run("show", "-", "--json", stdin=json.dumps(colliding))
    assert result.exit_code == 0
    info = json.loads(result.stdout)
    assert info["within_limits"] is False
    assert info["viable"] is False
    assert info["parameters"] is None
    assert info["collisions"][0]["a"] == "core"
    assert info["collisions"][0]["b"] == "core_F_R_R"
    human = run("show", "-", stdin=json.dumps(colliding))
    assert "within limits" in human.stdout and "no" in human.stdout


def test_distance_prints_the_integer_tree_edit_distance(gecko_file, tmp_path):
    snake = tmp_path / "snake.json"
    snake.write_text(example("snake").to_json())
    result = run("distance", str(gecko_file), str(snake))
    assert result.exit_code == 0
    assert result.stdout.strip() == str(tree_edit_distance(example("gecko"), example("snake")))
    same = run("distance", str(gecko_file), "-", stdin=example("gecko").to_json())
    assert same.stdout.strip() == "0"


@pytest.mark.parametrize(
    ("text", "fragment"),
    [
        ('{"type": "robot"}', "unknown module type 'robot'"),
        ('{"type": "core", "children": [{"face": "TOP", "type": "brick"}]}', "face TOP"),
        (
            '{"type": "core", "children": [{"face": "LEFT", "type": "brick"},'
            ' {"face": "LEFT", "type": "brick"}]}',
            "used twice",
        ),
        ('{"type": "core", "children": [{"face": "LEFT", "type": "core"}]}', "only be the root"),
        ('{"type": "core", "type": "core"}', "appears twice"),
        ('[{"type": "core"}]', "expected an object"),
        ('{"type": "core", ', "not valid JSON"),
        ("", "not valid JSON"),
    ],
)
def test_show_rejects_malformed_bodies_with_one_line_and_exit_2(text, fragment):
    assert_one_line_error(run("show", "-", stdin=text), fragment)


def test_missing_file_is_exit_2(tmp_path):
    result = run("show", str(tmp_path / "nope.json"))
    assert_one_line_error(result, "no such file")
    assert_one_line_error(run("distance", str(tmp_path / "x.json"), "-", stdin="{}"), "no such")


def test_bad_arguments_are_exit_2():
    assert_one_line_error(run("example", "cat"), "unknown example body 'cat'")
    assert_one_line_error(run("random", "--depth", "0"), "--depth")
    assert_one_line_error(run("random", "--seed", "-1"), "--seed")
    assert_one_line_error(run("distance", "-", "-"), "only one of A and B")


def test_every_body_command_has_help():
    for cmd in ("random", "example", "show", "mjcf", "distance"):
        result = run(cmd, "--help")
        assert result.exit_code == 0
        assert "Usage" in result.stdout


def test_mjcf_writes_a_model_that_mujoco_loads(gecko_file, tmp_path):
    pytest.importorskip("lamarckctl.sim.model")
    mujoco = pytest.importorskip("mujoco")
    out = tmp_path / "robot.xml"
    result = run("mjcf", str(gecko_file), "-o", str(out))
    assert result.exit_code == 0, result.output
    model = mujoco.MjModel.from_xml_path(str(out))
    assert model.nu == 6
    data = mujoco.MjData(model)
    mujoco.mj_step(model, data)
    to_stdout = run("mjcf", str(gecko_file))
    assert to_stdout.exit_code == 0
    assert to_stdout.stdout.strip() == out.read_text().strip()


def test_mjcf_rejects_a_malformed_body_before_building():
    assert_one_line_error(run("mjcf", "-", "-o", "x.xml", stdin="{"), "not valid JSON")


def test_body_mjcf_exports_an_individual_of_the_store(store_truth, tmp_path):
    import mujoco

    from lamarckctl.sim.model import build_model
    from lamarckctl.store.api import Store

    out = tmp_path / "robot.xml"
    res = runner.invoke(
        app,
        ["--db", str(store_truth.path), "body", "mjcf", "--individual",
         str(store_truth.viable_id), "-o", str(out)],
    )  # fmt: skip
    assert res.exit_code == 0, res.output
    with Store.open(store_truth.path, readonly=True) as store:
        body = Body.from_json(store.get_individual(store_truth.viable_id).genotype)
    loaded = mujoco.MjModel.from_xml_path(str(out))
    assert loaded.nbody == build_model(body).model.nbody
    assert loaded.nu == body.n_hinges


def test_body_mjcf_needs_a_file_or_an_individual(store_truth):
    res = runner.invoke(app, ["--db", str(store_truth.path), "body", "mjcf"])
    assert res.exit_code == 2 and "give a body FILE or --individual ID" in res.stderr
