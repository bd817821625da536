"""Compile an NLP's CasADi Functions to C once, cache the shared library on disk.

``PlanarModel(jit=True)`` and nlpsol's own ``jit`` option recompile on every
run (≈ 15 s for the HF-force NLP). Here the NLP Function ``nlp(x, p) -> (f, g)``
and every derivative Function IPOPT asks for (``nlp_f``, ``nlp_g``,
``nlp_grad_f``, ``nlp_jac_g``, ``nlp_grad``, and ``nlp_hess_l`` for an exact
Hessian) are generated into one C file, compiled with
``gcc -O1 -shared -fPIC`` and loaded with :func:`casadi.external`. nlpsol,
given the external, finds those Functions in the library by name
(``External::factory``), so nothing is differentiated or compiled at run time.

A derivative Function can be given in place of CasADi's own (``overrides``; the
robust NLP's Jacobian assembled scenario by scenario).

The library is keyed by a SHA-256 of the serialised NLP Function (the whole
graph, constants included) and of any override, the Hessian mode, the CasADi
version and the compiler flags; a cache hit costs one ``dlopen``. The cache directory is
``$MOUNTOPT_CACHE_DIR``, else ``$XDG_CACHE_HOME/mountopt``, else
``~/.cache/mountopt``.
"""

from __future__ import annotations

import hashlib
import os
import shutil
import subprocess
import tempfile
import time
from collections.abc import Mapping
from pathlib import Path
from typing import Any

import casadi as ca

from mountopt.errors import CompileError

__all__ = ["cache_directory", "compiled_nlp", "default_jit", "CompileError"]

FLAGS = ("-O1", "-shared", "-fPIC")


def cache_directory(cache_dir: str | os.PathLike | None = None) -> Path:
    """The directory of compiled NLPs (created if missing)."""
    if cache_dir is None:
        env = os.environ.get("MOUNTOPT_CACHE_DIR")
        if env:
            cache_dir = env
        else:
            base = os.environ.get("XDG_CACHE_HOME") or os.path.join(os.path.expanduser("~"),
                                                                    ".cache")
            cache_dir = os.path.join(base, "mountopt")
    path = Path(cache_dir)
    path.mkdir(parents=True, exist_ok=True)
    return path


def _key(nlp: ca.Function, hessian: str, compiler: str,
         overrides: Mapping[str, ca.Function]) -> str:
    h = hashlib.sha256()
    for part in (ca.__version__, compiler, " ".join(FLAGS), hessian):
        h.update(part.encode())
        h.update(b"\0")
    h.update(nlp.serialize().encode())
    for name in sorted(overrides):
        h.update(name.encode() + b"\0" + overrides[name].serialize().encode())
    return h.hexdigest()[:24]


def compiled_nlp(nlp: ca.Function, hessian_approximation: str = "limited-memory",
                 cache_dir: str | os.PathLike | None = None, compiler: str = "gcc",
                 verbose: bool = False, overrides: Mapping[str, ca.Function] | None = None
                 ) -> tuple[ca.Function, dict[str, Any]]:
    """The NLP as a compiled external Function with its derivatives, from the cache.

    Parameters
    ----------
    nlp : casadi.Function
        ``nlp(x, p) -> (f, g)``, named ``"nlp"``.
    hessian_approximation : {"limited-memory", "exact"}
        Which derivative Functions IPOPT will ask for.
    cache_dir : path, optional
        See :func:`cache_directory`.
    compiler : str
        C compiler command.
    verbose : bool
        Print what is compiled.
    overrides : dict, optional
        Derivative Functions to compile in place of CasADi's own, by IPOPT's name
        (e.g. ``{"nlp_jac_g": f}`` with the signature of ``nlp_jac_g``: the robust
        NLP's Jacobian assembled scenario by scenario). They must compute the same
        derivatives; they are part of the cache key.

    Returns
    -------
    (casadi.Function, dict)
        The external ``nlp`` and info: ``path``, ``cached`` (bool),
        ``compile_time`` [s], ``functions``.
    """
    if nlp.name() != "nlp":
        raise ValueError(f"compiled_nlp: the NLP Function must be named 'nlp'; got {nlp.name()!r}.")
    overrides = dict(overrides or {})
    for name, f in overrides.items():
        if f.name() != name:
            raise ValueError(f"compiled_nlp: the override for {name!r} is named {f.name()!r}.")
    directory = cache_directory(cache_dir)
    key = _key(nlp, hessian_approximation, compiler, overrides)
    so = directory / f"mountopt_nlp_{key}.so"
    info: dict[str, Any] = {"path": str(so), "cached": so.exists(), "compile_time": 0.0}
    if not so.exists():
        if shutil.which(compiler) is None:
            raise CompileError(f"jit=True needs a C compiler, and {compiler!r} was not found on "
                               "PATH. Install gcc or solve with jit=False (interpreted).")
        t0 = time.perf_counter()
        probe = ca.nlpsol("probe", "ipopt", nlp,
                          {"ipopt.hessian_approximation": hessian_approximation,
                           "ipopt.print_level": 0, "print_time": False})
        names = list(probe.get_function())
        with tempfile.TemporaryDirectory(dir=directory) as tmp:
            cname = f"mountopt_nlp_{key}.c"
            cg = ca.CodeGenerator(cname, {"with_header": False})
            cg.add(nlp)
            for n in names:
                cg.add(overrides[n] if n in overrides else probe.get_function(n))
            cg.generate(tmp + os.sep)
            out = Path(tmp) / (so.name + ".part")
            cmd = [compiler, *FLAGS, str(Path(tmp) / cname), "-o", str(out), "-lm"]
            if verbose:
                print(f"mountopt: compiling {len(names) + 1} NLP functions ({' '.join(cmd)})")
            res = subprocess.run(cmd, capture_output=True, text=True)
            if res.returncode != 0:
                raise CompileError(f"compiling the NLP failed ({' '.join(cmd)}):\n"
                                   f"{res.stderr[-2000:]}")
            os.replace(out, so)          # atomic: a concurrent run sees all or nothing
        info["compile_time"] = time.perf_counter() - t0
        info["functions"] = ["nlp", *names]
    return ca.external("nlp", str(so)), info


def default_jit(flag: bool | None) -> bool:
    """Whether to compile: ``flag`` if given (``--jit`` / ``--no-jit``), else on when gcc exists."""
    return shutil.which("gcc") is not None if flag is None else bool(flag)
