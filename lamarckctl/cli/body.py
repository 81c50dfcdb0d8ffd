"""``lamarckctl body``: make, show, compare and export bodies.

Bodies are read as JSON from a file or from stdin (``-``). A file that is not a valid body
(bad JSON, unknown type, a face the parent does not have, a face used twice, ...) is a
:class:`~lamarckctl.errors.GenotypeError`: one line on stderr, exit code 2. A valid body that
breaks the limits (collisions, over 25 parts or 12 hinges) is still shown, exported and compared
as given; ``show`` says that it is not within the limits.
"""

from __future__ import annotations

import sys
from pathlib import Path
from typing import TYPE_CHECKING, Any

import typer

from lamarckctl.cli import checks
from lamarckctl.cli.command import LamarckTyper
from lamarckctl.cli.options import FORCE
from lamarckctl.errors import ConfigError, GenotypeError

if TYPE_CHECKING:
    from lamarckctl.body import Body

# The body package (numpy, fcl, zss) is imported inside the commands so `--help` stays fast.

app = LamarckTyper(help="Make, show, compare and export robot bodies.", no_args_is_help=True)

_FILE_HELP = "A body JSON file, or - for stdin."
#: ``body random --depth`` bound: the body package's MAX_RANDOM_DEPTH, which is not imported
#: here so that ``--help`` stays fast (a test checks the two agree).
_MAX_DEPTH = 12


def read_body(source: str) -> Body:
    """Read and parse a body from a file path or ``-`` (stdin).

    Raises:
        ConfigError: the file does not exist, cannot be read, is not UTF-8 or is too long.
        GenotypeError: the text is not a valid body (or exceeds the bounds of body JSON).
    """
    from lamarckctl.body import MAX_INPUT_CHARS, Body
    from lamarckctl.inputs import read_text

    text = read_text(source, "a body JSON file (or - for stdin)", MAX_INPUT_CHARS)
    try:
        return Body.from_json(text)
    except GenotypeError as exc:
        raise GenotypeError(f"{'stdin' if source == '-' else source}: {exc}") from None


def _emit_body(body: Body) -> None:
    sys.stdout.write(body.to_json(indent=2) + "\n")
    sys.stdout.flush()


@app.command("random")
def random_cmd(
    depth: int = typer.Option(
        4,
        "--depth",
        help=f"Tree depth in levels, the core being level 1 (at most {_MAX_DEPTH}).",
        callback=checks.bounded(1, _MAX_DEPTH, "levels"),
    ),
    seed: int = typer.Option(0, "--seed", help="Random seed.", callback=checks.seed),
) -> None:
    """Print a random body (SPEC §1.4, limits applied) as JSON."""
    from lamarckctl.body import random_tree
    from lamarckctl.seeding import Purpose, rng_for

    _emit_body(random_tree(depth, rng_for(seed, 0, 0, Purpose.BODY_CLI)))


@app.command("example")
def example_cmd(
    name: str = typer.Argument(..., help="One of gecko, spider, snake."),
) -> None:
    """Print a reference body (gecko, spider or snake) as JSON."""
    from lamarckctl.body import example

    _emit_body(example(name))


def summary(body: Body) -> dict[str, Any]:
    """What ``body show --json`` prints: counts, limits, controller size and descriptors."""
    from lamarckctl.body import apply_limits, descriptors, find_collisions, path_name
    from lamarckctl.brain import n_params

    hinges = body.hinge_paths()
    collisions = find_collisions(body)
    return {
        "hash": body.hash,
        "modules": body.n_modules,
        "hinges": len(hinges),
        "hinge_order": [path_name(p) for p in hinges],
        "viable": body.viable,
        "parameters": n_params(len(hinges)) if hinges else None,
        "within_limits": apply_limits(body) == body,
        "collisions": [
            {"a": path_name(a), "b": path_name(b), "depth_m": d} for a, b, d in collisions
        ],
        "descriptors": descriptors(body).as_dict(),
    }


@app.command("show")
def show_cmd(
    file: str = typer.Argument(..., help=_FILE_HELP),
    as_json: bool = typer.Option(False, "--json", help="Print plain JSON instead of tables."),
) -> None:
    """Show a body: modules, hinges, viability, controller size P and descriptors."""
    body = read_body(file)
    info = summary(body)
    if as_json:
        from lamarckctl.cli.console import print_json

        print_json(info)
        return
    _print_summary(body, info)


def _yes(flag: bool) -> str:
    return "yes" if flag else "no"


def _print_summary(body: Body, info: dict[str, Any]) -> None:
    from lamarckctl.cli.console import print_table, table

    counts = {t: 0 for t in ("core", "brick", "hinge")}
    for _, node in body.bfs():
        counts[node.type.value] += 1
    overview = table(("what", "value"), title="body", show_header=False)
    overview.add_row(
        "modules", f"{info['modules']} (core 1, bricks {counts['brick']}, hinges {counts['hinge']})"
    )
    overview.add_row("viable", f"{_yes(info['viable'])} (needs at least 4 hinges)")
    params = info["parameters"]
    overview.add_row(
        "controller parameters P",
        "none (no hinges)" if params is None else f"{params} (1392 + 65 x {info['hinges']})",
    )
    overview.add_row("within limits", _yes(info["within_limits"]))
    overview.add_row("collision-free", _yes(not info["collisions"]))
    overview.add_row("hash", info["hash"][:16])
    print_table(overview)

    if info["hinge_order"]:
        order = table(("#", "path"), right=("#",), title="hinges (controller order)")
        for i, name in enumerate(info["hinge_order"]):
            order.add_row(str(i), name)
        print_table(order)

    desc = table(("descriptor", "value"), right=("value",), title="descriptors")
    for key, value in info["descriptors"].items():
        desc.add_row(key, f"{value:.4f}")
    print_table(desc)


@app.command("mjcf")
def mjcf_cmd(
    ctx: typer.Context,
    file: str | None = typer.Argument(None, help=_FILE_HELP + " Omit it with --individual."),
    output: Path | None = typer.Option(
        None,
        "-o",
        "--output",
        help="Where to write the MJCF XML; default: stdout.",
        show_default=False,
    ),
    individual: int | None = typer.Option(
        None,
        "--individual",
        help="Export the body of this individual of the store (--db).",
        callback=checks.store_id,
        show_default=False,
    ),
    force: bool = FORCE,
) -> None:
    """Export a body as MJCF (a MuJoCo XML model with the flat world)."""
    if (file is None) == (individual is None):
        raise ConfigError("give a body FILE or --individual ID, not both and not neither")
    clearance_m = 0.01
    if individual is not None:
        from lamarckctl.cli.render import individual_body

        body, clearance_m = individual_body(ctx, individual)
    else:
        assert file is not None
        body = read_body(file)
    if output is not None:
        checks.output_file(output, "--output", force)
    from lamarckctl.sim.model import mjcf_xml  # mujoco is imported only here

    xml = mjcf_xml(body, clearance_m)
    if output is None:
        sys.stdout.write(xml if xml.endswith("\n") else xml + "\n")
        return
    try:
        output.write_text(xml, encoding="utf-8")
    except OSError as exc:
        raise ConfigError(f"{output}: cannot write it ({exc.strerror})") from None
    from lamarckctl.cli.console import err

    err.print(f"wrote {output}", markup=False)


@app.command("distance")
def distance_cmd(
    a: str = typer.Argument(..., help=_FILE_HELP),
    b: str = typer.Argument(..., help=_FILE_HELP),
) -> None:
    """Print the tree edit distance between two bodies (an integer)."""
    if a == "-" and b == "-":
        raise ConfigError("only one of A and B can be - (stdin)")
    from lamarckctl.body import tree_edit_distance

    typer.echo(str(tree_edit_distance(read_body(a), read_body(b))))
