"""Compile an NLP's CasADi Functions to C once, cache the shared library on disk.

``PlanarModel(jit=True)`` and nlpsol's own ``jit`` option recompile on every
run (≈ 15 s for the HF-force NLP). Here the NLP Function ``nlp(x, p) -> (f, g)``
and every derivative Function IPOPT asks for (``nlp_f``, ``nlp_g``,
``nlp_grad_f``, ``nlp_jac_g``, ``nlp_grad``, and ``nlp_hess_l`` for an exact
Hessian) are generated into one C file, compiled with
``gcc -O1 -shared -fPIC`` (a large file: ``-O2``, below) and loaded with
:func:`casadi.external`. nlpsol,
given the external, finds those Functions in the library by name
(``External::factory``), so nothing is differentiated or compiled at run time.

A derivative Function can be given in place of CasADi's own (``overrides``; the
robust NLP's Jacobian assembled scenario by scenario), or a recipe that makes it
from the NLP (a :func:`functools.partial` of a function of the NLP, e.g.
:func:`~mountopt.design.jacobian.constraint_jacobian`): a recipe is called only
when the library is compiled, so a cache hit neither builds nor serialises the
derivative graph (``hf_force``: 0.7 s to build it, 0.4 s to serialise it).

The first compile of a large NLP is the first run's wall time (``hf_force``: a
12 MB C file, 16 s of gcc's CPU time at ``-O1``, 6.7 s at ``-O0``). Such a file
is compiled at ``-O0`` for the run that needs it, and at ``-O2`` by a detached,
niced ``gcc`` that outlives the run; later runs load the ``-O2`` library once it
is there, the ``-O0`` one until then. ``hf_force_with_pothole``'s constraint
Jacobian (a 6.9 MB C file of its own): 18 ms at ``-O1``, 15 ms at ``-O2`` (the same at
``-O3``), gcc 23 s against 31 s, which no run waits for. A small file is built at
``-O1`` at once, for the run that waits for it (``hf_force``'s 1.2 MB: 4.8 s of gcc at
``-O1``, 5.7 s at ``-O2``). Every level computes the same numbers, bit for bit (no
fast-math, no FMA contraction on the default x86-64 target).

The library is keyed by a SHA-256 of the serialised NLP Function (the whole
graph, constants included), of each override (a Function by its serialisation,
a recipe by its name, the source of the module that defines it and its ``key``), the
Hessian mode, the CasADi version and the compiler flags; a cache hit costs one
``dlopen``. The cache directory is
``$MOUNTOPT_CACHE_DIR``, else ``$XDG_CACHE_HOME/mountopt``, else
``~/.cache/mountopt``.
"""

from __future__ import annotations

import functools
import hashlib
import inspect
import os
import shlex
import shutil
import subprocess
import tempfile
import time
from collections.abc import Callable, Mapping
from pathlib import Path
from typing import Any

import casadi as ca

from mountopt.errors import CompileError

__all__ = ["cache_directory", "compiled_nlp", "default_jit"]

FLAGS = ("-O1", "-shared", "-fPIC")
FULL_FLAGS = ("-O2", "-shared", "-fPIC")
"""The flags of a large file's library, built in the background (the module docstring)."""
FAST_FLAGS = ("-O0", "-shared", "-fPIC")
FAST_FIRST_BYTES = 2_000_000
"""A generated C file larger than this (``hf_force``: 12 MB) is compiled with
:data:`FAST_FLAGS` first and with :data:`FULL_FLAGS` in the background (see the module
docstring); a smaller one with :data:`FLAGS` at once."""
FAST_SUFFIX = ".O0"
FULL_BUILD_PATIENCE = 3600.0
"""Seconds after which a background build that left no library counts as dead (the
next run then compiles with :data:`FULL_FLAGS` itself)."""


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


Override = ca.Function | Callable[[], ca.Function]
"""A derivative Function, or a recipe: a zero-argument callable that makes it."""


def _recipe_key(recipe: Callable[[], ca.Function]) -> bytes:
    """What a recipe's Function depends on besides the NLP: the function it calls (a
    ``partial`` is unwrapped) by name and by the source of the module defining it."""
    fn = recipe.func if isinstance(recipe, functools.partial) else recipe
    try:
        source = Path(inspect.getsourcefile(fn) or "").read_bytes()
    except (TypeError, OSError):
        source = b""
    # what else the recipe's Function depends on (``recipe.key``: e.g. the NLP's pointwise
    # rows, made by metric code outside the recipe's module)
    extra = getattr(recipe, "key", b"")
    return (f"{getattr(fn, '__module__', '')}.{getattr(fn, '__qualname__', repr(fn))}\0"
            .encode() + hashlib.sha256(source).digest() + hashlib.sha256(extra).digest())


def _key(nlp: ca.Function, hessian: str, compiler: str,
         overrides: Mapping[str, Override]) -> str:
    h = hashlib.sha256()
    for part in (ca.__version__, compiler, " ".join(FLAGS), " ".join(FULL_FLAGS), hessian):
        h.update(part.encode())
        h.update(b"\0")
    h.update(nlp.serialize().encode())
    for name in sorted(overrides):
        f = overrides[name]
        h.update(name.encode() + b"\0" + (f.serialize().encode() if isinstance(f, ca.Function)
                                           else b"recipe\0" + _recipe_key(f)))
    return h.hexdigest()[:24]


def compiled_nlp(nlp: ca.Function, hessian_approximation: str = "limited-memory",
                 cache_dir: str | os.PathLike | None = None, compiler: str = "gcc",
                 verbose: bool = False, overrides: Mapping[str, Override] | None = None,
                 fast_first: bool | None = None) -> tuple[ca.Function, dict[str, Any]]:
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
        NLP's Jacobian assembled scenario by scenario), or recipes making them (a
        ``functools.partial`` of a function of ``nlp``; called on a compile only, so
        the recipe must depend on nothing but ``nlp`` and its module's code). They
        must compute the same derivatives; they are part of the cache key.
    fast_first : bool, optional
        On a cache miss, compile with :data:`FAST_FLAGS` for this run and with
        :data:`FULL_FLAGS` in a background process for the next ones (default: when the
        generated C file is larger than :data:`FAST_FIRST_BYTES`).

    Returns
    -------
    (casadi.Function, dict)
        The external ``nlp`` and info: ``path``, ``cached`` (bool),
        ``compile_time`` [s], ``functions`` (on a compile), ``optimisation`` (the
        ``-O`` level of the loaded library).
    """
    if nlp.name() != "nlp":
        raise ValueError(f"compiled_nlp: the NLP Function must be named 'nlp'; got {nlp.name()!r}.")
    overrides = dict(overrides or {})
    for name, f in overrides.items():
        if isinstance(f, ca.Function) and f.name() != name:
            raise ValueError(f"compiled_nlp: the override for {name!r} is named {f.name()!r}.")
        if not isinstance(f, ca.Function) and not callable(f):
            raise ValueError(f"compiled_nlp: the override for {name!r} must be a Function or "
                             f"a callable making one; got {f!r}.")
    directory = cache_directory(cache_dir)
    key = _key(nlp, hessian_approximation, compiler, overrides)
    so = directory / f"mountopt_nlp_{key}.so"
    fast = directory / f"mountopt_nlp_{key}.so{FAST_SUFFIX}"
    info: dict[str, Any] = {"path": str(so), "cached": True, "compile_time": 0.0,
                            "optimisation": FLAGS[0]}
    if so.exists():
        if fast.exists():          # a large file's: the background build's flags
            info["optimisation"] = FULL_FLAGS[0]
        return ca.external("nlp", str(so)), info
    if fast.exists():
        builds = list(directory.glob(f"build-{key}-*"))
        if any(time.time() - b.stat().st_mtime < FULL_BUILD_PATIENCE for b in builds):
            # the full build of an earlier run is still going: its -O0 library meanwhile
            info.update(path=str(fast), optimisation=FAST_FLAGS[0])
            return ca.external("nlp", str(fast)), info
        for b in builds:               # a full build that died: this run does it
            shutil.rmtree(b, ignore_errors=True)
        fast_first = False
    if shutil.which(compiler) is None:
        raise CompileError(f"jit=True needs a C compiler, and {compiler!r} was not found on "
                           "PATH. Install gcc or solve with jit=False (interpreted).")
    t0 = time.perf_counter()
    probe = ca.nlpsol("probe", "ipopt", nlp,
                      {"ipopt.hessian_approximation": hessian_approximation,
                       "ipopt.print_level": 0, "print_time": False})
    names = list(probe.get_function())
    build = Path(tempfile.mkdtemp(prefix=f"build-{key}-", dir=directory))
    cname = f"mountopt_nlp_{key}.c"
    cg = ca.CodeGenerator(cname, {"with_header": False})
    cg.add(nlp)
    for n in names:
        f = overrides.get(n)
        if f is not None and not isinstance(f, ca.Function):
            f = f()
            if f.name() != n:
                shutil.rmtree(build, ignore_errors=True)
                raise ValueError(f"compiled_nlp: the override made for {n!r} is "
                                 f"named {f.name()!r}.")
        cg.add(probe.get_function(n) if f is None else f)
    cg.generate(str(build) + os.sep)
    source = build / cname
    first = fast_first if fast_first is not None else (
        source.stat().st_size > FAST_FIRST_BYTES)
    # a large file (its -O0 library built now, or by an earlier run) gets FULL_FLAGS
    target, flags = ((fast, FAST_FLAGS) if first
                     else (so, FULL_FLAGS if fast.exists() else FLAGS))
    out = build / (target.name + ".part")
    cmd = [compiler, *flags, str(source), "-o", str(out), "-lm"]
    if verbose:
        print(f"mountopt: compiling {len(names) + 1} NLP functions ({' '.join(cmd)})"
              + (f"; the {FULL_FLAGS[0]} build follows in the background" if first else ""))
    res = subprocess.run(cmd, capture_output=True, text=True)
    if res.returncode != 0:
        shutil.rmtree(build, ignore_errors=True)
        raise CompileError(f"compiling the NLP failed ({' '.join(cmd)}):\n"
                           f"{res.stderr[-2000:]}")
    os.replace(out, target)              # atomic: a concurrent run sees all or nothing
    if first:
        _full_build_in_background(compiler, source, so, build)
    else:
        shutil.rmtree(build, ignore_errors=True)
    info.update(path=str(target), cached=False, compile_time=time.perf_counter() - t0,
                functions=["nlp", *names], optimisation=flags[0])
    return ca.external("nlp", str(target)), info


def _full_build_in_background(compiler: str, source: Path, so: Path, build: Path) -> None:
    """Compile ``source`` with :data:`FULL_FLAGS` into ``so`` in a detached, niced process
    that outlives this one (the next run loads it); the build folder goes with it."""
    part = build / (so.name + ".part")
    script = (f"{shlex.join([compiler, *FULL_FLAGS, str(source), '-o', str(part), '-lm'])} && "
              f"mv -f {shlex.quote(str(part))} {shlex.quote(str(so))}; "
              f"rm -rf {shlex.quote(str(build))}")
    nice = "nice -n 10 " if shutil.which("nice") else ""
    # sh starts the build in the background and exits: the build is nobody's child here
    subprocess.run(["sh", "-c", f"{nice}sh -c {shlex.quote(script)} </dev/null "
                                ">/dev/null 2>&1 &"], check=False, start_new_session=True)


def default_jit(flag: bool | None) -> bool:
    """Whether to compile: ``flag`` if given (``--jit`` / ``--no-jit``), else on when gcc exists."""
    return shutil.which("gcc") is not None if flag is None else bool(flag)
