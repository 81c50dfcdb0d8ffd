"""How messages count things: ``1 run``, ``2 runs``; never ``run(s)``.

A neutral module (like :mod:`lamarckctl.errors`): every package words its messages with it.
"""

from __future__ import annotations

__all__ = ["count", "plural"]


def plural(n: int, noun: str, many: str | None = None) -> str:
    """``noun`` for one, else ``many`` (default ``noun + "s"``): ``plural(2, "seed")`` → seeds."""
    return noun if n == 1 else (many or noun + "s")


def count(n: int, noun: str, many: str | None = None) -> str:
    """``n`` and the noun in its number: ``count(1, "run")`` → ``1 run``, ``count(3, "run")``."""
    return f"{n} {plural(n, noun, many)}"
