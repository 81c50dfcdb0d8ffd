"""The project's controlled studies, one folder each: its runner, tables code and tests.

A study here needs no evolution: it draws its bodies directly and learns them with the library
(:mod:`lamarckctl`), so it can ask one question with more power than a campaign's runs. Each
study's data lives in ``docs/STUDY/`` and its write-up in ``docs/STUDY.md``.
"""

# First, before anything imports numpy: importing lamarckctl fixes the floating-point kernels
# (portable arithmetic), so every study module computes with the library's arithmetic.
import lamarckctl  # noqa: E402, F401
