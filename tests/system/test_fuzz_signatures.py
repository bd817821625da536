"""Every public signature fuzzed: bad values fail clearly or give a finite result.

The registry (tests/support/fuzz_registry.py) says how to call each public
callable with valid arguments; each number, string and sequence argument then
gets every bad value of its table (NaN, ±inf, 0, −1, 1e300, a word, a number with
units, an empty list, a lone string or scalar for a sequence, a wrong type). A
call must raise a :class:`mountopt.MountoptError` whose message names the
argument, or return a result whose numbers are all finite. A public callable that
is in neither the registry nor the exemption list (with its reason) fails
:func:`test_every_public_callable_is_fuzzed_or_exempt`: a new function cannot
skip validation unnoticed.
"""

from __future__ import annotations

import fuzz_registry as fz
import pytest

CASES = fz.cases()


def test_every_public_callable_is_fuzzed_or_exempt():
    public = fz.public_callables()
    missing = sorted(set(public) - set(fz.REGISTRY) - set(fz.EXEMPT))
    assert not missing, f"public callables neither fuzzed nor exempt (add them to " \
                        f"tests/support/fuzz_registry.py): {missing}"
    both = sorted(set(fz.REGISTRY) & set(fz.EXEMPT))
    assert not both, f"both fuzzed and exempt: {both}"
    stale = sorted(n for n in fz.EXEMPT if n not in public)
    assert not stale, f"exempt names that are no longer public: {stale}"
    assert all(reason.strip() for reason in fz.EXEMPT.values())


@pytest.mark.parametrize("name", sorted(fz.REGISTRY))
def test_the_base_call_succeeds_with_finite_numbers(name):
    fn, kw = fz.REGISTRY[name].build()
    assert fz.finite(fn(**kw))


@pytest.mark.parametrize("name,arg,bad", CASES,
                         ids=[f"{n}-{a}-{b!r:.20}" for n, a, b in CASES])
def test_a_bad_value_fails_clearly_or_gives_a_finite_result(name, arg, bad):
    kind, detail = fz.run_case(name, arg, bad)
    assert kind in ("clear", "correct"), detail


def test_a_function_without_validation_would_fail_the_fuzz(monkeypatch):
    """The fuzz sees a callable that skips validation (a NaN through, a TypeError)."""
    def unchecked(x: float = 1.0) -> float:
        return 2.0 * x
    monkeypatch.setitem(fz.REGISTRY, "unchecked", fz.Entry(lambda: (unchecked, {"x": 1.0})))
    kinds = {fz.run_case("unchecked", "x", bad)[0] for bad in fz.bad_values(1.0)}
    assert "silent" in kinds and "traceback" in kinds
