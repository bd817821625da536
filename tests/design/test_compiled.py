"""The compiled-NLP cache's fast first build: a library at -O0 for the run that needs it,
the -O2 one built in the background for the next runs, both computing the same numbers
(bit for bit); a small NLP's library at -O1 at once.

Reference: the NLP's own (interpreted) CasADi Function at the same point.
"""

from __future__ import annotations

import shutil
import time

import numpy as np
import pytest
from vehicles import decoupled

from mountopt.design import DesignProblem, DesignVariable, at_most, compiled_nlp
from mountopt.design.nlp import build_nlp
from mountopt.metrics import MountMass, StaticSag

pytestmark = pytest.mark.skipif(shutil.which("gcc") is None, reason="needs gcc")


def _nlp():
    prob = DesignProblem(decoupled(), [DesignVariable("mounts.fv.D", 0.02, 0.1,
                                                      ties=("mounts.rv.D",))],
                         MountMass(), [at_most(StaticSag(), 4e-3)], n_elements=2)
    return build_nlp(prob)


def _wait_for(path, timeout=600.0):
    end = time.monotonic() + timeout
    while not path.exists() and time.monotonic() < end:
        time.sleep(0.2)
    return path.exists()


def test_a_fast_first_build_is_replaced_by_the_full_one(tmp_path):
    nlp = _nlp()
    x, p = nlp.x0 + 0.3, nlp.param_vector()
    f_ref, g_ref = (np.array(v) for v in nlp.fun(x, p))
    fast, info = compiled_nlp(nlp.fun, cache_dir=tmp_path, fast_first=True)
    assert not info["cached"] and info["optimisation"] == "-O0"
    assert info["path"].endswith(".so.O0")
    f0, g0 = (np.array(v) for v in fast(x, p))
    np.testing.assert_allclose(f0, f_ref, rtol=1e-13)
    np.testing.assert_allclose(g0, g_ref, rtol=1e-13, atol=1e-300)
    full = tmp_path / info["path"].rsplit("/", 1)[-1].removesuffix(".O0")
    # a run while the background build goes loads the -O0 library (or, if the build is
    # done by then, the -O2 one): nothing is compiled again
    _, meanwhile = compiled_nlp(nlp.fun, cache_dir=tmp_path)
    assert meanwhile["cached"] and meanwhile["path"] in (info["path"], str(full))
    assert _wait_for(full), "the background -O2 build left no library"
    again, info2 = compiled_nlp(nlp.fun, cache_dir=tmp_path)
    assert info2["cached"] and info2["optimisation"] == "-O2" and info2["path"] == str(full)
    f1, g1 = (np.array(v) for v in again(x, p))
    np.testing.assert_array_equal(f1, f0)
    np.testing.assert_array_equal(g1, g0)
    assert not list(tmp_path.glob("build-*"))          # the build folder went with it
    # a background build that died (no library, no build folder): the next run builds
    # the full library itself, at -O2
    full.unlink()
    lib, info3 = compiled_nlp(nlp.fun, cache_dir=tmp_path)
    assert not info3["cached"] and info3["optimisation"] == "-O2" and full.exists()
    np.testing.assert_array_equal(np.array(lib(x, p)[1]), g0)


def test_a_small_nlp_is_built_at_o1_at_once(tmp_path):
    _, info = compiled_nlp(_nlp().fun, cache_dir=tmp_path)
    assert not info["cached"] and info["optimisation"] == "-O1"
    assert [q.name for q in tmp_path.iterdir()] == [info["path"].rsplit("/", 1)[-1]]
