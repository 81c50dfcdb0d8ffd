"""The command classes behind every ``lamarckctl`` command: conventional help, one-line errors.

Every command group is a :class:`LamarckTyper`, whose commands are :class:`LamarckCommand` and
whose groups are :class:`LamarckGroup`. Together they give the whole CLI one behaviour:

- help in click's plain layout (paragraphs re-wrapped to the terminal, never broken mid-line),
  with conventional metavars — ``INTEGER``, ``FLOAT``, ``TEXT``, ``PATH``, none for a flag — and
  arguments in the usage line as ``NAME`` (``[NAME]`` when optional);
- every error as one line on stderr, ``error: ...``, and its exit code: 2 when what the user
  typed is wrong (Typer's own usage errors included), 1 when a valid command failed, 130 on
  Ctrl-C (143 for a driver stopped by SIGTERM), 141 and nothing said when the reader of its
  output goes away (``… | head``). An unexpected exception is a one-line
  "internal error" too; with the environment variable ``LAMARCKCTL_TRACEBACK=1`` it propagates
  with its traceback.
"""

from __future__ import annotations

import os
import signal
import sys
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any, NoReturn

import typer
from typer.core import TyperArgument, TyperCommand, TyperGroup, TyperOption

from lamarckctl.errors import ConfigError, LamarckError

__all__ = [
    "LamarckTyper",
    "LamarckCommand",
    "LamarckGroup",
    "metavar",
    "help_records",
    "TRACEBACK_ENV",
]

#: Set to 1 to see the traceback of an unexpected exception instead of a one-line message.
TRACEBACK_ENV = "LAMARCKCTL_TRACEBACK"

_TYPE_METAVARS: dict[Any, str] = {
    int: "INTEGER",
    float: "FLOAT",
    str: "TEXT",
    bool: "BOOLEAN",
    Path: "PATH",
}


def metavar(param: Any) -> str | None:
    """The conventional metavar of a parameter: its own if it has one, else by its type.

    Flags have none; an argument is named by its name in capitals (``FILE``); an option by
    its type (``INTEGER``, ``FLOAT``, ``TEXT``, ``PATH``; a repeatable option by its items').
    """
    if param.metavar is not None:
        return str(param.metavar) or None
    if isinstance(param, TyperOption) and (param.is_flag or param.count):
        return None
    if isinstance(param, TyperArgument):
        return (param.name or "").upper() or None
    annotation = param.type_descriptor.annotation
    if param.type_descriptor.is_list:
        annotation = getattr(annotation, "__args__", (str,))[0]
    return _TYPE_METAVARS.get(annotation, getattr(annotation, "__name__", "VALUE").upper())


def _prepare(params: Sequence[Any]) -> None:
    """Give every parameter its conventional metavar, and every text one the no-empty rule."""
    for p in params:
        if p.metavar is None and metavar(p) is not None:
            p.metavar = metavar(p)
        annotation = p.type_descriptor.annotation
        if annotation is str or (p.type_descriptor.is_list and str in annotation.__args__):
            p.callback = _refusing_empty(p.callback)


def _refusing_empty(inner: Callable[..., Any] | None) -> Callable[..., Any]:
    """A parameter callback that refuses an empty (or blank) text before ``inner`` runs."""

    def callback(ctx: typer.Context, param: Any, value: Any) -> Any:
        from lamarckctl.cli.checks import param_name

        values = value if isinstance(value, list | tuple) else [value]
        if any(isinstance(v, str) and not v.strip() for v in values):
            raise ConfigError(f"{param_name(param)}: empty; give a value")
        return inner(ctx, param, value) if inner is not None else value

    return callback


def help_records(
    command: Any, ctx: typer.Context
) -> tuple[list[tuple[str, str]], list[tuple[str, str]]]:
    """The (name, help) rows of a command's arguments and of its options, as --help shows them.

    An option's row is click's (``-j, --workers INTEGER``, the help, then ``[default: ...]``);
    an argument's is its metavar and help, with its default when it is optional.
    """
    arguments: list[tuple[str, str]] = []
    options: list[tuple[str, str]] = []
    for p in command.get_params(ctx):
        if getattr(p, "hidden", False):
            continue
        if isinstance(p, TyperArgument):
            text = p.help or ""
            if not p.required and p.default is not None and p.show_default:
                text = f"{text}  [default: {p.default}]".strip()
            arguments.append((metavar(p) or "", text))
        else:
            record = p.get_help_record(ctx)
            if record is not None:
                options.append(record)
    return arguments, options


def _format_params(command: Any, ctx: typer.Context, formatter: Any) -> None:
    arguments, options = help_records(command, ctx)
    for title, rows in (("Arguments", arguments), ("Options", options)):
        if rows:
            with formatter.section(title):
                formatter.write_dl(rows)


def _usage_pieces(self: Any, ctx: typer.Context) -> list[str]:
    pieces = [self.options_metavar] if self.options_metavar else []
    for p in self.get_params(ctx):
        if isinstance(p, TyperArgument):
            name = metavar(p) or ""
            if p.nargs != 1:
                name += "..."
            pieces.append(name if p.required else f"[{name}]")
        else:
            pieces.extend(p.get_usage_pieces(ctx))
    return pieces


#: What to do instead of repeating an option, where there is something to say.
_REPEAT_HINTS = {
    "--experiment": "a command uses one experiment; `inspect runs --all` lists the runs of every "
    "one, and stats compares two with EXP:CONDITION operands "
    "(`stats welch --a A:lamarck,no-novelty --b B:lamarck,no-novelty`)",
}


def refuse_repeats(command: Any, ctx: typer.Context, args: Sequence[str]) -> None:
    """Refuse an option that takes one value given more than once (click keeps the last).

    Repeatable options and plain flags are left alone; a flag pair (``--novelty/--no-novelty``)
    given twice is refused too, since the two may contradict.

    Raises:
        ConfigError: ``-e/--experiment given 2 times; ...``.
    """
    if ctx.resilient_parsing:
        return
    try:
        _, _, order = command.make_parser(ctx).parse_args(args=list(args))
    except Exception:  # noqa: BLE001 - the parse that follows reports its own errors
        return
    counts: dict[int, int] = {}
    for param in order:
        counts[id(param)] = counts.get(id(param), 0) + 1
    for param in dict.fromkeys(order):
        n = counts[id(param)]
        if n < 2 or not isinstance(param, TyperOption) or param.multiple or param.count:
            continue
        if param.is_flag and not param.secondary_opts:
            continue
        names = "/".join([*sorted(param.opts, key=len), *param.secondary_opts])
        if param.is_flag:
            raise ConfigError(f"{names} given {n} times; give one of them, once")
        hint = _REPEAT_HINTS.get(max(param.opts, key=len), "it takes one value")
        raise ConfigError(f"{names} given {n} times; {hint}; give it once")


class LamarckCommand(TyperCommand):
    """A command with conventional metavars and usage line."""

    def __init__(self, *args: Any, **kwargs: Any) -> None:
        super().__init__(*args, **kwargs)
        _prepare(self.params)

    def parse_args(self, ctx: typer.Context, args: list[str]) -> list[str]:  # type: ignore[override]
        refuse_repeats(self, ctx, args)
        return super().parse_args(ctx, args)

    def collect_usage_pieces(self, ctx: typer.Context) -> list[str]:  # type: ignore[override]
        return _usage_pieces(self, ctx)

    def format_options(self, ctx: typer.Context, formatter: Any) -> None:  # type: ignore[override]
        _format_params(self, ctx, formatter)


def _one_line(text: str) -> str:
    return " ".join(text.split())


def _usage_message(exc: typer.TyperException) -> str:
    """A Typer usage error as lamarckctl words it: ``--seed: ...; see `lamarckctl run -h```."""
    from lamarckctl.cli.checks import param_name

    def lower(text: str) -> str:
        text = _one_line(text).rstrip(".")
        return text[:1].lower() + text[1:]

    param = getattr(exc, "param", None)
    if type(exc) is typer.BadParameter and param is not None and exc.param_hint is None:
        message = f"{param_name(param)}: {lower(exc.message)}"
    else:
        message = lower(exc.format_message())
    ctx = getattr(exc, "ctx", None)
    if ctx is not None:
        see = f"`{ctx.command_path} --help`"
        message += f" See {see}" if message.endswith("?") else f"; see {see}"
    return message


class LamarckGroup(TyperGroup):
    """A group that runs its commands under lamarckctl's error rules (see the module)."""

    def __init__(self, *args: Any, **kwargs: Any) -> None:
        super().__init__(*args, **kwargs)
        _prepare(self.params)

    def collect_usage_pieces(self, ctx: typer.Context) -> list[str]:  # type: ignore[override]
        return [*_usage_pieces(self, ctx), self.subcommand_metavar or "COMMAND [ARGS]..."]

    def parse_args(self, ctx: typer.Context, args: list[str]) -> list[str]:  # type: ignore[override]
        refuse_repeats(self, ctx, args)
        return super().parse_args(ctx, args)

    def format_options(self, ctx: typer.Context, formatter: Any) -> None:  # type: ignore[override]
        _format_params(self, ctx, formatter)
        self.format_commands(ctx, formatter)

    def format_commands(self, ctx: typer.Context, formatter: Any) -> None:  # type: ignore[override]
        """The commands, each with the whole first sentence of its help, wrapped (never cut)."""
        rows = []
        for name in self.list_commands(ctx):
            cmd = self.get_command(ctx, name)
            if cmd is not None and not cmd.hidden:
                rows.append((name, cmd.get_short_help_str(limit=10_000)))
        if rows:
            with formatter.section("Commands"):
                formatter.write_dl(rows)

    def invoke(self, ctx: typer.Context) -> Any:  # type: ignore[override]
        try:
            result = super().invoke(ctx)
            sys.stdout.flush()  # a broken pipe shows here, not in the interpreter's last flush
            return result
        except (typer.Exit, typer.Abort, typer.TyperException):
            raise  # exits, and usage errors for main() below
        except LamarckError as exc:
            _error(str(exc))
            raise typer.Exit(exc.exit_code) from None
        except KeyboardInterrupt as exc:
            _error("interrupted", prefix="")
            # A driver stopped by SIGTERM says so (Stopped.signum); a bare Ctrl-C is SIGINT.
            raise typer.Exit(128 + int(getattr(exc, "signum", signal.SIGINT))) from None
        except BrokenPipeError as exc:
            if not _stdout_gone():
                _internal_error(exc)  # another pipe (a worker's, a socket) broke: say so
            # The reader of stdout went away (`lamarckctl query … | head`): stop quietly, as
            # `cat` does, with SIGPIPE's exit status, and keep the interpreter's final flush
            # from failing again.
            devnull = os.open(os.devnull, os.O_WRONLY)
            os.dup2(devnull, sys.stdout.fileno())
            os.close(devnull)
            raise typer.Exit(128 + signal.SIGPIPE) from None
        except Exception as exc:
            _internal_error(exc)

    def main(  # type: ignore[override]
        self,
        args: Sequence[str] | None = None,
        prog_name: str | None = None,
        complete_var: str | None = None,
        standalone_mode: bool = True,
        **extra: Any,
    ) -> Any:
        """Typer's main loop, with usage errors as one line (exit 2) instead of a panel."""
        try:
            result = super().main(
                args=args,
                prog_name=prog_name,
                complete_var=complete_var,
                standalone_mode=False,
                **extra,
            )
        except typer.TyperException as exc:
            if type(exc).__name__ == "NoArgsIsHelpError":
                # A group given no command: its help, as for --help, but exit 2.
                sys.stdout.write(exc.format_message().rstrip("\n") + "\n")
            else:
                _error(_usage_message(exc))
            code = exc.exit_code
        except typer.Abort:
            _error("aborted")
            code = 1
        except LamarckError as exc:  # from a callback of the root's own options
            _error(str(exc))
            code = exc.exit_code
        else:
            if not standalone_mode:
                return result
            code = result if isinstance(result, int) else 0
        if not standalone_mode:
            return code
        sys.exit(code)


def _error(message: str, prefix: str = "error: ") -> None:
    from lamarckctl.cli.console import err

    err.print(prefix + _one_line(message), markup=False, soft_wrap=True)


class LamarckTyper(typer.Typer):
    """A Typer app whose commands and groups are lamarckctl's (help and errors as above)."""

    def __init__(self, **kwargs: Any) -> None:
        kwargs.setdefault("cls", LamarckGroup)
        kwargs.setdefault("no_args_is_help", True)
        kwargs.setdefault("rich_markup_mode", None)
        kwargs.setdefault("add_completion", False)
        kwargs.setdefault("pretty_exceptions_enable", False)
        super().__init__(**kwargs)

    def command(  # type: ignore[override]
        self, name: str | None = None, *, cls: type[TyperCommand] | None = None, **kwargs: Any
    ) -> Callable[[Callable[..., Any]], Callable[..., Any]]:
        return super().command(name, cls=cls or LamarckCommand, **kwargs)


def _internal_error(exc: BaseException) -> NoReturn:
    """An unexpected exception: one line and exit 1, or the traceback with TRACEBACK_ENV=1."""
    if os.environ.get(TRACEBACK_ENV) == "1":
        raise exc
    _error(f"internal error ({type(exc).__name__}: {exc}); {TRACEBACK_ENV}=1 shows the traceback")
    raise typer.Exit(1) from None


def _stdout_gone() -> bool:
    """Whether stdout is a pipe or socket whose reader has gone away (POLLERR or POLLHUP)."""
    import select

    try:
        fd = sys.stdout.fileno()
        poller = select.poll()
        poller.register(fd, select.POLLOUT)
        events = poller.poll(0)
    except (AttributeError, OSError, ValueError):
        return False
    return any(ev & (select.POLLERR | select.POLLHUP) for _, ev in events)
