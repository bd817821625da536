"""Sphinx extension of the mountopt manual: what is generated from the package at build time.

- The API reference: one page per subpackage of ``import mountopt as mo`` (found from
  ``mo.__all__``), listing that subpackage's ``__all__``, and one page per public name. The
  pages are written into ``docs/api/`` (not committed) before the sources are read, so a
  module that is renamed or a name that moves between modules needs no edit here.
- A resolver for cross-references written against implementation paths
  (``mountopt.physics.model.PlanarModel``, a type hint's module): it imports the object and
  points the reference at the public page of that same object.
- ``.. mountopt-cli::``: the CLI reference, from :func:`mountopt.cli.main.build_parser`.
- ``.. mountopt-reproduce::``: the figures and the summary of ``mountopt reproduce``, run
  at build time into ``docs/_build/generated/`` (never committed).
- The notebook gallery: ``notebooks/*.ipynb`` copied into ``docs/gallery/`` (not committed).
"""

from __future__ import annotations

import contextlib
import importlib
import inspect
import os
import re
import shutil
import time
from dataclasses import dataclass, field
from pathlib import Path
from types import ModuleType
from typing import Any

from docutils import nodes
from docutils.statemachine import StringList
from sphinx.application import Sphinx
from sphinx.util import logging
from sphinx.util.docutils import SphinxDirective
from sphinx.util.nodes import nested_parse_with_titles

LOG = logging.getLogger(__name__)
DOCS = Path(__file__).resolve().parents[1]
REPO = DOCS.parent
API_DIR = DOCS / "api"
STUB_DIR = API_DIR / "generated"
GALLERY_DIR = DOCS / "gallery"
GENERATED = DOCS / "_build" / "generated"
_FACE: list[PublicFace] = []


# --------------------------------------------------------------------------------------------
# The public face
# --------------------------------------------------------------------------------------------

@dataclass
class PublicFace:
    """What ``import mountopt as mo`` offers, and where each object is documented."""

    subpackages: dict[str, ModuleType] = field(default_factory=dict)
    """Short name -> subpackage (or layer module such as ``mountopt.errors``)."""
    members: dict[str, list[str]] = field(default_factory=dict)
    """Subpackage short name -> the names of its ``__all__``, as documented."""
    modules: dict[str, str] = field(default_factory=dict)
    """Full module name of every documented (non-subpackage) module -> its page name."""
    canonical: dict[int, str] = field(default_factory=dict)
    """id(object) -> the full dotted name of its page."""
    pages: dict[str, tuple[str, Any]] = field(default_factory=dict)
    """Full dotted name -> (kind, object) for every generated page."""
    top: dict[str, str] = field(default_factory=dict)
    """Every name of ``mo.__all__`` -> the full dotted name it is documented under."""
    _keep: list[Any] = field(default_factory=list)


def _kind(obj: Any) -> str:
    if inspect.ismodule(obj):
        return "module"
    if inspect.isclass(obj):
        return "exception" if issubclass(obj, BaseException) else "class"
    if callable(obj):
        return "function"
    return "data"


def _register(face: PublicFace, full: str, obj: Any) -> None:
    face.pages[full] = (_kind(obj), obj)
    if _kind(obj) != "data":            # a constant's value may be shared (an int, a str)
        face.canonical.setdefault(id(obj), full)
        face._keep.append(obj)


def public_face() -> PublicFace:
    """Walk ``mo.__all__`` and every subpackage's ``__all__``."""
    import mountopt as mo

    face = PublicFace()
    names = list(mo.__all__)
    for name in sorted(names):
        obj = getattr(mo, name)
        if inspect.ismodule(obj) and obj.__name__ == f"mountopt.{name}":
            face.subpackages[name] = obj
    for short, pkg in face.subpackages.items():
        face.members[short] = []
        for name in getattr(pkg, "__all__", []):
            obj = getattr(pkg, name)
            full = f"{pkg.__name__}.{name}"
            if inspect.ismodule(obj):
                face.modules[obj.__name__] = obj.__name__
                _register(face, obj.__name__, obj)
            else:
                _register(face, full, obj)
            face.members[short].append(name)
    for name in names:
        if name.startswith("__"):
            continue
        obj = getattr(mo, name)
        if inspect.ismodule(obj):
            if name in face.subpackages:
                face.top[name] = obj.__name__
            else:
                if obj.__name__ not in face.modules:
                    face.modules[obj.__name__] = obj.__name__
                    _register(face, obj.__name__, obj)
                face.top[name] = obj.__name__
        elif id(obj) in face.canonical:
            face.top[name] = face.canonical[id(obj)]
        else:                                   # only on the top level: its own page
            full = f"mountopt.{name}"
            _register(face, full, obj)
            face.top[name] = full
    # the members of documented plain modules (mo.comfort.weighting, ...)
    for modname in face.modules:
        mod = importlib.import_module(modname)
        for name in getattr(mod, "__all__", []):
            obj = getattr(mod, name)
            if _kind(obj) != "data":
                face.canonical.setdefault(id(obj), f"{modname}.{name}")
                face._keep.append(obj)
    return face


# --------------------------------------------------------------------------------------------
# Writing the API pages
# --------------------------------------------------------------------------------------------

def _title(text: str, char: str = "=") -> list[str]:
    return [text, char * len(text), ""]


def data_doc(package: str, name: str, obj: Any) -> str:
    """The docstring written under a constant (``NAME = ...`` then a string), if any."""
    import sys

    from sphinx.pycode import ModuleAnalyzer
    for modname in sorted(m for m in list(sys.modules) if m == package
                          or m.startswith(package + ".")):
        mod = sys.modules[modname]
        if getattr(mod, name, None) is not obj:
            continue
        try:
            docs = ModuleAnalyzer.for_module(modname).find_attr_docs()
        except Exception:                   # noqa: BLE001 - no source: no docstring
            continue
        if ("", name) in docs:
            return "\n".join(docs[("", name)]).strip()
    return ""


def _summary_line(obj: Any, doc: str | None = None) -> str:
    if doc is None:
        doc = inspect.getdoc(obj) or ""
    return doc.strip().split("\n\n")[0].replace("\n", " ") if doc else ""


def _stub(full: str, kind: str, obj: Any) -> str:
    module, _, name = full.rpartition(".")
    lines = _title(name if kind != "module" else full)
    if kind == "module":
        lines += [f".. automodule:: {full}", "   :members:", "   :show-inheritance:", ""]
    elif kind in ("class", "exception"):
        lines += [f".. currentmodule:: {module}", "", f".. auto{kind}:: {name}", "   :members:"]
        if obj.__bases__ != (object,):
            lines.append("   :show-inheritance:")
        lines.append("")
    elif kind == "function":
        lines += [f".. currentmodule:: {module}", "", f".. autofunction:: {name}", ""]
    else:
        text = repr(obj)
        if len(text) > 600:
            text = text[:600] + " ..."
        doc = data_doc(module, name, obj)
        lines += [f".. currentmodule:: {module}", "", f".. py:data:: {name}", ""]
        if doc:
            body = doc.splitlines()
            escape_magnitudes(body)
            lines += [f"   {line}" if line else "" for line in body] + [""]
        lines += [f"   Its value, a ``{type(obj).__name__}``:", "", "   .. code-block:: text",
                  ""]
        lines += [f"      {line}" for line in text.splitlines()] + [""]
    return "\n".join(lines) + "\n"


def _subpackage_page(face: PublicFace, short: str) -> str:
    pkg = face.subpackages[short]
    lines = _title(f"``{pkg.__name__}``")
    lines += [f".. automodule:: {pkg.__name__}", "   :no-members:", "",
              f".. currentmodule:: {pkg.__name__}", ""]
    groups: dict[str, list[str]] = {"class": [], "exception": [], "function": [],
                                    "module": [], "data": []}
    toc = []
    for name in face.members[short]:
        obj = getattr(pkg, name)
        kind = _kind(obj)
        if kind == "module":
            groups["module"].append(obj.__name__)
            toc.append(f"generated/{obj.__name__}")
        else:
            groups[kind].append(name)
            toc.append(f"generated/{pkg.__name__}.{name}")
    heads = {"class": "Classes", "exception": "Exceptions", "function": "Functions",
             "module": "Modules", "data": "Constants"}
    for kind, names in groups.items():
        if not names:
            continue
        lines += _title(heads[kind], "-")
        rows = []
        for name in names:
            target = name if kind != "module" else name
            obj = importlib.import_module(name) if kind == "module" else getattr(pkg, name)
            doc = data_doc(pkg.__name__, name, obj) if kind == "data" else None
            summary = _escape_bars(_summary_line(obj, doc))
            role = {"class": "class", "exception": "exc", "function": "func",
                    "module": "mod", "data": "data"}[kind]
            ref = f":{role}:`~{pkg.__name__}.{target}`" if kind != "module" \
                else f":mod:`{target}`"
            rows.append((ref, summary))
        lines += [".. list-table::", "   :widths: 30 70", ""]
        for ref, summary in rows:
            lines += [f"   * - {ref}", f"     - {summary or ' '}"]
        lines.append("")
    lines += [".. toctree::", "   :hidden:", ""] + [f"   {t}" for t in toc] + [""]
    return "\n".join(lines) + "\n"


def _top_page(face: PublicFace) -> str:
    import mountopt as mo
    lines = _title("``mountopt``: the top level")
    lines += [".. automodule:: mountopt", "   :no-members:", "",
              "Every name of ``import mountopt as mo``, and the page that documents it "
              "(``mo.NAME`` is the same object as the one on that page).", "",
              ".. list-table::", "   :header-rows: 1", "   :widths: 25 75", "",
              "   * - ``mo.`` name", "     - documented as"]
    own = []
    in_pkgs = {getattr(face.subpackages[s], n).__name__ for s in face.members
               for n in face.members[s] if inspect.ismodule(getattr(face.subpackages[s], n))}
    for name in sorted(face.top, key=str.lower):
        full = face.top[name]
        kind = face.pages[full][0] if full in face.pages else "module"
        role = {"class": "class", "exception": "exc", "function": "func", "module": "mod",
                "data": "data"}[kind]
        lines += [f"   * - ``{name}``", f"     - :{role}:`{full}`"]
        if full == f"mountopt.{name}" and full in face.pages:
            own.append(f"generated/{full}")
        elif kind == "module" and name not in face.subpackages and full not in in_pkgs:
            own.append(f"generated/{full}")
    lines += ["", f"``mo.__version__`` is ``{mo.__version__}``.", ""]
    lines += [".. toctree::", "   :hidden:", ""] + [f"   {t}" for t in own] + [""]
    return "\n".join(lines) + "\n"


def _index_page(face: PublicFace) -> str:
    lines = _title("API reference")
    lines += ["The public face of the package, by subpackage. Each subpackage's ``__init__`` "
              "is its public face (its ``__all__``); these pages are generated from those "
              "lists when the manual is built. ``import mountopt as mo`` gives the main "
              "names directly (:doc:`mountopt`).", "",
              ".. toctree::", "   :maxdepth: 1", "", "   mountopt"]
    lines += [f"   {face.subpackages[s].__name__}" for s in face.subpackages]
    return "\n".join(lines) + "\n"


def _write(path: Path, text: str) -> None:
    """Write only on change, so that an unchanged page is not read again."""
    if not path.exists() or path.read_text(encoding="utf-8") != text:
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_text(text, encoding="utf-8")


def write_api(face: PublicFace, api_dir: Path = API_DIR) -> set[Path]:
    """Write the API pages into ``api_dir``; return the files written (others are removed)."""
    stubs = api_dir / STUB_DIR.relative_to(API_DIR)
    written = {api_dir / "index.rst": _index_page(face),
               api_dir / "mountopt.rst": _top_page(face)}
    for short, pkg in face.subpackages.items():
        written[api_dir / f"{pkg.__name__}.rst"] = _subpackage_page(face, short)
    for full, (kind, obj) in face.pages.items():
        written[stubs / f"{full}.rst"] = _stub(full, kind, obj)
    for path, text in written.items():
        _write(path, text)
    for stale in api_dir.rglob("*.rst"):
        if stale not in written:
            stale.unlink()
    return set(written)


# --------------------------------------------------------------------------------------------
# References to implementation paths
# --------------------------------------------------------------------------------------------

def _has_field(cls: Any, attr: str) -> bool:
    """An attribute without a class-level value: a dataclass field, an annotated name, one
    that the class's docstring lists (``attr : type``) or that its code sets (``self.attr``)."""
    if not inspect.isclass(cls):
        return False
    for k in cls.__mro__:
        if attr in getattr(k, "__dataclass_fields__", {}) or attr in k.__dict__.get(
                "__annotations__", {}):
            return True
        if re.search(rf"^\s*{re.escape(attr)}\s*:", inspect.getdoc(k) or "", re.M):
            return True
        try:
            if re.search(rf"\bself\.{re.escape(attr)}\s*[:=]", inspect.getsource(k)):
                return True
        except (OSError, TypeError):
            pass
    return False


def _locate(target: str, contexts: list[str]) -> tuple[Any, str, str] | None:
    """The object a dotted ``target`` names, tried in each context first, then as is.

    Returns (object, member, module): ``member`` is the rest of the target when it names an
    attribute without a page of its own (a field, a constant of a class), ``object`` then
    being its owner; ``module`` is where the lookup started.
    """
    candidates = [f"{c}.{target}" for c in contexts if c] + [target]
    for cand in candidates:
        parts = cand.split(".")
        for i in range(len(parts), 0, -1):
            modname = ".".join(parts[:i])
            try:
                obj: Any = importlib.import_module(modname)
            except Exception:                      # noqa: BLE001 - not a module: shorter
                continue
            rest = parts[i:]
            found: tuple[Any, str, str] | None = (obj, "", modname)
            for j, attr in enumerate(rest):
                owner = obj
                if not hasattr(obj, attr):
                    found = (owner, ".".join(rest[j:]), modname) \
                        if _has_field(owner, attr) and j == len(rest) - 1 else None
                    break
                obj = getattr(obj, attr)
                if not (inspect.ismodule(obj) or inspect.isclass(obj) or callable(obj)):
                    found = (owner, ".".join(rest[j:]), modname) if inspect.isclass(owner) \
                        or j < len(rest) - 1 else (obj, "", modname)
                    break
                found = (obj, "", modname)
            if found is not None:
                return found
            break
    return None


def _contexts(node: Any) -> list[str]:
    """Where a reference is looked up: its class, its module, the documented object's own
    module (a stub's ``currentmodule`` is the public one), and ``mountopt``."""
    out = []
    module, cls = node.get("py:module"), node.get("py:class")
    if module and cls:
        out.append(f"{module}.{cls}")
    if module:
        out.append(module)
    face = _FACE[0]
    doc = node.get("refdoc", "").rsplit("/", 1)[-1]
    if doc in face.pages:
        obj = face.pages[doc][1]
        real = obj.__name__ if inspect.ismodule(obj) else getattr(obj, "__module__", None)
        if real:
            if cls:
                out.append(f"{real}.{cls}")
            out.append(real)
    out.append("mountopt")
    return out


def _unique_in_package(target: str) -> tuple[Any, str, str] | None:
    """``Name.rest`` where exactly one object called ``Name`` lives in mountopt's modules."""
    import sys
    head = target.split(".")[0]
    hits = {}
    for modname, mod in list(sys.modules.items()):
        if modname.startswith("mountopt") and mod is not None and head in vars(mod):
            hits.setdefault(id(vars(mod)[head]), modname)
    if len(hits) != 1:
        return None
    return _locate(target, [next(iter(hits.values()))])


def _canonical(face: PublicFace, obj: Any) -> str | None:
    if id(obj) in face.canonical:
        return face.canonical[id(obj)]
    if inspect.ismodule(obj) and (obj.__name__ in face.modules or any(
            p.__name__ == obj.__name__ for p in face.subpackages.values())):
        return obj.__name__
    return None


def _on_missing_reference(app: Sphinx, env: Any, node: Any, contnode: Any) -> Any:
    if node.get("refdomain") != "py":
        return None
    target = node.get("reftarget", "")
    face = _FACE[0]
    found = _locate(target.lstrip("~."), _contexts(node))
    if found is None:
        found = _unique_in_package(target.lstrip("~."))
    if found is None:
        return None                   # names nothing: the warning stays
    obj, member, where = found
    canonical = _canonical(face, obj)
    if canonical is None and callable(obj) and "." in getattr(obj, "__qualname__", ""):
        # a method of a documented class (reached through another path)
        owner_path, meth = obj.__qualname__.rsplit(".", 1)
        owner = _locate(owner_path, [obj.__module__])
        if owner is not None and _canonical(face, owner[0]):
            canonical, member = _canonical(face, owner[0]), meth
    if canonical is None:
        # it exists in mountopt but has no page (an internal module or helper): plain text
        return contnode if where.startswith("mountopt") else None
    domain = env.get_domain("py")
    refdoc = node.get("refdoc", "")
    tries = [(node.get("reftype", "obj"), f"{canonical}.{member}" if member else canonical)]
    if member:
        tries.append(("obj", f"{canonical}.{member}"))
    tries.append(("obj", canonical))       # an undocumented member: its owner's page
    for typ, new in tries:
        if new == target:
            continue
        ref = domain.resolve_xref(env, refdoc, app.builder, typ, new, node, contnode)
        if ref is not None:
            return ref
    return contnode


# --------------------------------------------------------------------------------------------
# Docstrings: the house writes magnitudes as |F_T|
# --------------------------------------------------------------------------------------------

_LITERAL = re.compile(r"(``.+?``|`[^`]*`)")


def _escape_bars(text: str) -> str:
    """``|`` outside inline literals and roles as ``\\|`` (reST reads ``|x|`` as a substitution)."""
    parts = _LITERAL.split(text)
    return "".join(p if i % 2 else re.sub(r"(?<!\\)\|", r"\\|", p)
                   for i, p in enumerate(parts))


def escape_magnitudes(lines: list[str]) -> None:
    """Escape the ``|`` of magnitudes (``|F_T|``, ``|W_k|``) in a docstring, in place.

    The package's docstrings write a magnitude as ``|x|``, as its README and MODEL.md do.
    Lines of literal blocks, directives' bodies (math, code) and doctests are left alone,
    as are lines that start with ``|`` or ``+`` (tables, line blocks).
    """
    literal_indent: int | None = None
    for i, line in enumerate(lines):
        stripped = line.lstrip()
        indent = len(line) - len(stripped)
        if literal_indent is not None:
            if not stripped or indent > literal_indent:
                continue
            literal_indent = None
        if stripped.startswith((">>>", "...", "| ", "+-", "+=")) or stripped == "|":
            continue
        if stripped.startswith(".. ") or stripped.endswith("::"):
            literal_indent = indent
            if stripped.startswith(".. "):
                continue
        lines[i] = line[:indent] + _escape_bars(stripped)


def _on_docstring(app: Sphinx, what: str, name: str, obj: Any, options: Any,
                  lines: list[str]) -> None:
    escape_magnitudes(lines)


# --------------------------------------------------------------------------------------------
# The CLI reference
# --------------------------------------------------------------------------------------------

@contextlib.contextmanager
def _columns(n: int):
    old = os.environ.get("COLUMNS")
    os.environ["COLUMNS"] = str(n)
    try:
        yield
    finally:
        if old is None:
            os.environ.pop("COLUMNS", None)
        else:
            os.environ["COLUMNS"] = old


def cli_text() -> str:
    """The reStructuredText of the CLI reference: each command's ``--help``, in order."""
    import argparse

    from mountopt.cli.main import build_parser

    with _columns(90):
        parser = build_parser()
        lines = ["``mountopt``", "-" * 12, "", ".. code-block:: text", ""]
        lines += ["   " + s for s in parser.format_help().splitlines()] + [""]
        sub = next(a for a in parser._actions if isinstance(a, argparse._SubParsersAction))
        for name, p in sub.choices.items():
            head = f"``mountopt {name}``"
            lines += [f".. _cli-{name}:", "", head, "-" * len(head), "",
                      ".. code-block:: text", ""]
            lines += ["   " + s if s else "" for s in p.format_help().splitlines()] + [""]
    return "\n".join(lines) + "\n"


class CliDirective(SphinxDirective):
    """``.. mountopt-cli::``: every subcommand's help, generated from the parser."""

    has_content = False

    def run(self) -> list[nodes.Node]:
        node = nodes.section()
        node.document = self.state.document
        nested_parse_with_titles(self.state, StringList(cli_text().splitlines(),
                                                        source="mountopt-cli"), node)
        return node.children


# --------------------------------------------------------------------------------------------
# The figures of ``mountopt reproduce``
# --------------------------------------------------------------------------------------------

def run_reproduce(app: Sphinx) -> None:
    out = GENERATED / "reproduce"
    stamp = out / "summary.txt"
    if stamp.exists() and os.environ.get("MOUNTOPT_DOCS_REPRODUCE") != "always":
        return
    import matplotlib
    matplotlib.use("Agg")
    import mountopt as mo
    t0 = time.perf_counter()
    mo.reproduce(out, verbose=False)
    LOG.info("mountopt reproduce for the manual: %.1f s", time.perf_counter() - t0)


class ReproduceDirective(SphinxDirective):
    """``.. mountopt-reproduce::``: every figure ``reproduce`` wrote, and its summary."""

    has_content = False

    def run(self) -> list[nodes.Node]:
        out = GENERATED / "reproduce"
        rel = "/" + out.relative_to(DOCS).as_posix()
        lines = []
        for png in sorted(out.glob("*.png"), key=lambda p: _fig_key(p.name)):
            self.env.note_dependency(str(png))
            lines += [f".. figure:: {rel}/{png.name}", "   :width: 75%", "",
                      f"   ``{png.name}`` (with its data in ``{png.stem}.csv``)", ""]
        lines += ["``summary.txt``, as this build wrote it:", "",
                  ".. code-block:: text", ""]
        summary = (out / "summary.txt").read_text(encoding="utf-8").splitlines()
        lines += ["   " + s if s else "" for s in summary] + [""]
        node = nodes.section()
        node.document = self.state.document
        nested_parse_with_titles(self.state, StringList(lines, source="mountopt-reproduce"),
                                 node)
        return node.children


def _fig_key(name: str) -> tuple[int, str]:
    digits = "".join(c for c in name.split("_")[0] if c.isdigit())
    return (int(digits) if digits else 99, name)


# --------------------------------------------------------------------------------------------
# The gallery
# --------------------------------------------------------------------------------------------

def copy_notebooks() -> None:
    GALLERY_DIR.mkdir(exist_ok=True)
    sources = sorted((REPO / "notebooks").glob("*.ipynb"))
    names = {p.name for p in sources}
    for stale in GALLERY_DIR.glob("*.ipynb"):
        if stale.name not in names:
            stale.unlink()
    for src in sources:
        dst = GALLERY_DIR / src.name
        if not dst.exists() or dst.read_bytes() != src.read_bytes():
            shutil.copyfile(src, dst)


# --------------------------------------------------------------------------------------------

def _on_builder_inited(app: Sphinx) -> None:
    face = public_face()
    _FACE[:] = [face]
    write_api(face)
    copy_notebooks()
    run_reproduce(app)


def setup(app: Sphinx) -> dict[str, Any]:
    app.connect("builder-inited", _on_builder_inited)
    app.connect("missing-reference", _on_missing_reference)
    app.connect("autodoc-process-docstring", _on_docstring, priority=600)  # after numpydoc
    app.add_directive("mountopt-cli", CliDirective)
    app.add_directive("mountopt-reproduce", ReproduceDirective)
    return {"version": "1", "parallel_read_safe": True, "parallel_write_safe": True}
