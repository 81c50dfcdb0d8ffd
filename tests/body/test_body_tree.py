"""The tree genotype: construction rules, canonical JSON, hash, BFS order and signatures."""

from __future__ import annotations

import json

import pytest

from lamarckctl.body import Body, Face, ModuleType, Node, example, path_name
from lamarckctl.errors import GenotypeError

B, H, C = ModuleType.BRICK, ModuleType.HINGE, ModuleType.CORE


def test_children_are_kept_in_face_order_whatever_the_input_order():
    a = Node(C, 0, ((Face.RIGHT, Node(B)), (Face.FRONT, Node(H))))
    assert [f for f, _ in a.children] == [Face.FRONT, Face.RIGHT]
    b = Node(C, 0, ((Face.FRONT, Node(H)), (Face.RIGHT, Node(B))))
    assert Body(a) == Body(b)
    assert Body(a).to_json() == Body(b).to_json()
    assert Body(a).hash == Body(b).hash


def test_json_round_trip_and_canonical_string():
    body = example("gecko")
    text = body.to_json()
    assert Body.from_json(text) == body
    assert Body.from_json(body.to_json(indent=2)) == body
    assert json.loads(text) == body.to_dict()
    assert text == json.dumps(json.loads(text), sort_keys=True, separators=(",", ":"))


@pytest.mark.parametrize(
    ("text", "fragment"),
    [
        ('{"type": "robot"}', "unknown module type 'robot'"),
        ('{"type": "core", "children": [{"face": "TOP", "type": "brick"}]}', "face TOP"),
        (
            '{"type": "core", "children": [{"face": "LEFT", "type": "brick"},'
            ' {"face": "LEFT", "type": "hinge"}]}',
            "face LEFT of a core is used twice",
        ),
        ('{"type": "core", "type": "brick"}', "key 'type' appears twice"),
        ('{"type": "core", "children": [{"face": "LEFT", "type": "core"}]}', "only be the root"),
        ('{"type": "brick", "rotation": 0}', "root must be the core"),
        ('{"type": "core", "children": [{"type": "brick"}]}', "needs a 'face'"),
        ('{"type": "core", "children": [{"face": "UP", "type": "brick"}]}', "unknown face"),
        (
            '{"type": "core", "children": [{"face": "LEFT", "type": "hinge", "rotation": 30}]}',
            "rotation 30",
        ),
        (
            '{"type": "core", "children": [{"face": "FRONT", "type": "hinge", "children": '
            '[{"face": "LEFT", "type": "brick"}]}]}',
            "face LEFT is not allowed on a hinge",
        ),
        ('[{"type": "core"}]', "expected an object"),
        ('{"type": "core", "children": {"face": "LEFT"}}', "'children' must be a list"),
        ("{", "not valid JSON"),
    ],
)
def test_malformed_bodies_raise_genotype_errors_naming_the_problem(text, fragment):
    with pytest.raises(GenotypeError, match=None) as info:
        Body.from_json(text)
    assert fragment in str(info.value)
    assert "\n" not in str(info.value)


def test_hinge_order_is_bfs_with_faces_in_order():
    body = example("spider")
    names = [path_name(p) for p in body.hinge_paths()]
    assert names == [
        "core_F",
        "core_B",
        "core_L",
        "core_R",
        "core_F_F_F",
        "core_B_F_F",
        "core_L_F_F",
        "core_R_F_F",
    ]


def test_signature_lists_face_type_rotation_from_the_core():
    body = example("spider")
    assert body.signature((Face.LEFT, Face.FRONT, Face.FRONT)) == (
        ("LEFT", "hinge", 0),
        ("FRONT", "brick", 0),
        ("FRONT", "hinge", 90),
    )


def test_replace_returns_a_new_body_and_leaves_the_input_alone():
    body = example("snake")
    before = body.to_json()
    cut = body.replace((Face.FRONT, Face.FRONT), None)
    assert cut.n_modules == 2
    assert body.to_json() == before


def test_keep_drops_every_module_not_kept_with_its_subtree():
    # FRONT brick with a LEFT hinge under it, and a RIGHT hinge on the core.
    body = Body(
        Node(C, 0, ((Face.FRONT, Node(B, 0, ((Face.LEFT, Node(H)),))), (Face.RIGHT, Node(H))))
    )
    assert body.keep(set(body.paths())) == body
    assert body.keep({()}) == Body.core_only()
    # Dropping the FRONT brick takes its hinge even though the hinge's path is listed.
    kept = body.keep({(), (Face.FRONT, Face.LEFT), (Face.RIGHT,)})
    assert kept == Body(Node(C, 0, ((Face.RIGHT, Node(H)),)))
    assert body.keep({(), (Face.FRONT,)}).paths() == [(), (Face.FRONT,)]
