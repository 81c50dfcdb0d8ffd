"""The reference bodies ship as package data and are what docs/bodies.md says they are."""

from __future__ import annotations

import tomllib
from importlib import resources
from pathlib import Path

import pytest

from lamarckctl.body import EXAMPLE_NAMES, Body, ModuleType, example, path_name
from lamarckctl.errors import ConfigError

ROOT = Path(__file__).resolve().parents[2]


def test_example_files_are_package_data_in_canonical_form():
    data = tomllib.loads((ROOT / "pyproject.toml").read_text())
    setuptools = data["tool"]["setuptools"]
    assert "lamarckctl.body.examples" in setuptools["packages"]
    assert "*.json" in setuptools["package-data"]["lamarckctl.body.examples"]
    for name in EXAMPLE_NAMES:
        text = resources.files("lamarckctl.body").joinpath("examples", f"{name}.json").read_text()
        assert text == example(name).to_json(indent=2) + "\n"


def test_unknown_example_names_the_choices():
    with pytest.raises(ConfigError, match="gecko, spider, snake"):
        example("cat")


def test_gecko_has_two_front_legs_a_spine_and_two_rear_legs():
    body = example("gecko")
    assert (body.n_modules, body.n_hinges) == (13, 6)
    hinges = [path_name(p) for p in body.hinge_paths()]
    assert hinges == [
        "core_B",
        "core_L",
        "core_R",
        "core_B_F_F",
        "core_B_F_F_F_L",
        "core_B_F_F_F_R",
    ]


def test_spider_has_four_legs_of_two_hinges():
    body = example("spider")
    assert (body.n_modules, body.n_hinges) == (17, 8)
    assert len(body.root.children) == 4
    for _, leg in body.root.children:
        kinds = []
        node = leg
        while True:
            kinds.append(node.type)
            if not node.children:
                break
            node = node.children[0][1]
        assert kinds == [ModuleType.HINGE, ModuleType.BRICK, ModuleType.HINGE, ModuleType.BRICK]


def test_snake_is_a_chain_whose_hinge_axes_alternate():
    body = example("snake")
    assert (body.n_modules, body.n_hinges) == (9, 8)
    assert all(len(n.children) <= 1 for _, n in body.bfs())
    rotations = [n.rotation for p, n in body.bfs() if p]
    assert rotations == [0] + [90] * 7


def test_examples_are_distinct_values():
    bodies = [example(n) for n in EXAMPLE_NAMES]
    assert len({b.hash for b in bodies}) == 3
    assert all(isinstance(b, Body) for b in bodies)
