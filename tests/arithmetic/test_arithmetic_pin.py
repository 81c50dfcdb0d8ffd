"""The pin: which environment it writes before numpy loads, and what it never touches.

Every case runs on a plain dict standing in for the environment (the process's own is never
changed here), with the CPU's flags and architecture given.
"""

from __future__ import annotations

import pytest

import lamarckctl.arithmetic.pin as pin_mod
from lamarckctl.arithmetic.pin import KERNEL_VAR, L2_VAR, PORTABLE_KERNEL, PORTABLE_SIMD
from lamarckctl.arithmetic.pin import pin_kernels as pin

V3 = {"avx", "avx2", "bmi1", "bmi2", "f16c", "fma", "abm", "movbe", "xsave", "sse2"}


@pytest.fixture
def cpu(monkeypatch: pytest.MonkeyPatch):  # type: ignore[no-untyped-def]
    state = {"flags": set(V3), "machine": "x86_64"}
    monkeypatch.setattr(pin_mod, "_cpu_flags", lambda: state["flags"])
    monkeypatch.setattr(pin_mod.platform, "machine", lambda: state["machine"])
    return state


def test_an_avx2_cpu_gets_the_portable_kernels_and_children_inherit_them(cpu) -> None:  # type: ignore[no-untyped-def]
    env: dict[str, str] = {}
    p = pin(env, numpy_loaded=False)
    assert p.pinned and p.kernel_source == "pinned" and p.simd_source == "pinned"
    assert env[KERNEL_VAR] == PORTABLE_KERNEL
    assert env["NPY_ENABLE_CPU_FEATURES"] == PORTABLE_SIMD
    # A child process started with that environment knows the values are lamarckctl's own.
    child = dict(env)
    c = pin(child, numpy_loaded=False)
    assert c.pinned and c.kernel_source == "pinned" and child == env


def test_a_kernel_the_site_set_is_respected_and_said(cpu) -> None:  # type: ignore[no-untyped-def]
    env = {KERNEL_VAR: "Sandybridge", L2_VAR: "524288"}
    p = pin(env, numpy_loaded=False)
    assert env[KERNEL_VAR] == "Sandybridge" and env[L2_VAR] == "524288"
    assert not p.pinned and p.kernel_source == "site"
    assert f"{KERNEL_VAR}=Sandybridge set by the site is respected" in p.note
    assert f"{L2_VAR}=524288" in p.note


def test_a_site_value_that_replaced_a_parents_pin_is_the_sites(cpu) -> None:  # type: ignore[no-untyped-def]
    env: dict[str, str] = {}
    pin(env, numpy_loaded=False)
    env[KERNEL_VAR] = "Nehalem"  # e.g. a cluster node's job environment
    p = pin(env, numpy_loaded=False)
    assert env[KERNEL_VAR] == "Nehalem" and p.kernel_source == "site" and not p.pinned


def test_the_sites_ufunc_features_are_respected(cpu) -> None:  # type: ignore[no-untyped-def]
    env = {"NPY_DISABLE_CPU_FEATURES": "X86_V4"}
    p = pin(env, numpy_loaded=False)
    assert "NPY_ENABLE_CPU_FEATURES" not in env and p.simd_source == "site" and not p.pinned


@pytest.mark.parametrize(
    ("flags", "machine", "says"),
    [
        (V3 - {"avx2"}, "x86_64", "lacks avx2"),
        (V3 - {"fma", "movbe"}, "x86_64", "lacks fma, movbe"),
        (V3, "aarch64", "x86-64 only; this is aarch64"),
    ],
)
def test_a_cpu_that_cannot_run_the_portable_kernels_runs_unpinned(
    cpu, flags, machine, says
) -> None:  # type: ignore[no-untyped-def]
    cpu["flags"], cpu["machine"] = flags, machine
    env: dict[str, str] = {}
    p = pin(env, numpy_loaded=False)
    assert env == {} and not p.pinned and says in p.note


def test_too_late_or_switched_off_writes_nothing(cpu) -> None:  # type: ignore[no-untyped-def]
    env: dict[str, str] = {}
    p = pin(env, numpy_loaded=True)
    assert env == {} and not p.pinned and "imported before lamarckctl" in p.note
    env = {"LAMARCKCTL_ARITHMETIC": "native"}
    p = pin(env, numpy_loaded=False)
    assert env == {"LAMARCKCTL_ARITHMETIC": "native"} and not p.pinned and p.mode == "native"


def test_the_emulation_hook_gives_each_process_the_next_kernel(cpu, tmp_path) -> None:  # type: ignore[no-untyped-def]
    base = {
        "LAMARCKCTL_ARITHMETIC": "native",
        "LAMARCKCTL_EMULATE_KERNEL": "Sandybridge,Nehalem",
        "LAMARCKCTL_EMULATE_KERNEL_DIR": str(tmp_path),
    }
    kernels = []
    for _ in range(3):
        env = dict(base)
        p = pin(env, numpy_loaded=False)
        kernels.append((p.emulated, env.get(KERNEL_VAR), p.kernel_source))
    assert kernels == [
        ("Sandybridge", "Sandybridge", "emulated"),
        ("Nehalem", "Nehalem", "emulated"),
        ("Sandybridge", "Sandybridge", "emulated"),
    ]
    # Portable arithmetic overrides the emulated CPU's choice, as it does a real CPU's.
    env = dict(base, LAMARCKCTL_ARITHMETIC="portable")
    p = pin(env, numpy_loaded=False)
    assert p.pinned and env[KERNEL_VAR] == PORTABLE_KERNEL and p.emulated is not None


def test_the_test_process_computes_as_the_workers_it_spawns() -> None:
    """tests/conftest.py imports lamarckctl before numpy: otherwise inline runs here and
    process workers would compute with different kernels (and the store would refuse them)."""
    from lamarckctl.arithmetic import current_pin

    here = current_pin()
    if here.kernel_source == "site" or here.note.startswith("this CPU lacks"):
        pytest.skip(f"no portable kernels here: {here.note}")
    assert "imported before lamarckctl" not in here.note


def test_a_parents_pin_is_dropped_on_a_cpu_that_cannot_run_it(cpu) -> None:  # type: ignore[no-untyped-def]
    """A job started from a pinned process lands on a node without AVX2: the inherited
    values would make numpy refuse to load and OpenBLAS crash, so they are taken away."""
    env: dict[str, str] = {}
    pin(env, numpy_loaded=False)
    cpu["flags"] = V3 - {"avx2"}
    child = dict(env)
    p = pin(child, numpy_loaded=False)
    assert not p.pinned and "lacks avx2" in p.note
    assert KERNEL_VAR not in child and "NPY_ENABLE_CPU_FEATURES" not in child
    # A site's own value is never taken away, even there.
    site = {KERNEL_VAR: "Nehalem"}
    pin(site, numpy_loaded=False)
    assert site == {KERNEL_VAR: "Nehalem"}
