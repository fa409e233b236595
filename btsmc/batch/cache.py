"""The numba cache key of the batch kernels, derived from their sources (docs/batch.md).

numba caches each compiled function keyed by its own source file only: a kernel that compiles
in a law from another module (btsmc/batch/laws.py registers them) would keep running the old
machine code after an edit of that law, or of a constant it reads. `kernel_sources` therefore
walks every function the kernels compile in, from the kernel modules' compiled functions
through the globals each one names (functions, modules, and names imported from other
modules, such as btsmc/health.py's bounds), and collects their source files; `cache_key` is
the digest of those files. `fresh_cache` drops the cached machine code of every one of those
files whenever the key changed, so that a kernel can never run an old copy of a law.

Deriving the key parses and hashes some thirty files; a process's start-up would pay it each
time (docs/engines.md#start-up). `fresh_cache` therefore remembers the last derivation (MEMO):
the sources, the key, and the modification time and size of every source file of the package,
the way numba stamps its own cache; while every file of the package stands as it was, the key
is taken from there, and any edit anywhere in btsmc/ derives it again.
"""

from __future__ import annotations

import ast
import hashlib
import importlib
import inspect
import json
import os
import sys
from collections.abc import Iterator
from functools import cache
from pathlib import Path
from types import CodeType, FunctionType, ModuleType

from numba.core.dispatcher import Dispatcher

PACKAGE_ROOT = Path(__file__).resolve().parent.parent
"""btsmc/: only sources under it are followed (numba and numpy keep their own caches right)"""

KERNEL_MODULES = (
    "btsmc.batch.laws",
    "btsmc.batch.control",
    "btsmc.batch.analytic",
    "btsmc.batch.mujoco_laws",
    "btsmc.batch.sensing",
    "btsmc.wind.field",
    "btsmc.batch.single",
    "btsmc.single.encode",
    "btsmc.batch.flown_law",
    "btsmc.single.kernels",
)
"""the modules whose compiled functions the batch engine calls"""

MARK = "batch_sources.sha256"
"""the file, in each cache directory, that holds the key its cached machine code was built at"""

MEMO = "batch_sources.json"
"""the file, in btsmc/batch/'s cache directory, that remembers the last derivation: the
package's file stamps, the kernel modules, the sources and the key"""


def _names(code: CodeType) -> Iterator[str]:
    """The global names a code object and its nested code objects load."""
    yield from code.co_names
    for const in code.co_consts:
        if isinstance(const, CodeType):
            yield from _names(const)


def _statements(body: list[ast.stmt]) -> Iterator[ast.stmt]:
    """Every statement of `body`, nested ones included (an import is a statement: this finds
    all of them without visiting the expressions, the bulk of a module's nodes)."""
    for node in body:
        yield node
        for name in ("body", "orelse", "finalbody", "handlers", "cases"):
            inner = getattr(node, name, None)
            if isinstance(inner, list):
                yield from _statements(inner)  # type: ignore[arg-type]


@cache
def _imports_of(path: Path) -> dict[str, str]:
    """{name: module} for the `from module import name` statements of a btsmc source file."""
    out = {}
    for node in _statements(ast.parse(path.read_text(encoding="utf-8")).body):
        if isinstance(node, ast.ImportFrom) and node.module and node.level == 0:
            for alias in node.names:
                out[alias.asname or alias.name] = node.module
    return out


def _source(obj: object) -> Path | None:
    """The btsmc source file of a function or module, or None outside the package."""
    try:
        name = inspect.getsourcefile(obj)  # type: ignore[arg-type]
    except TypeError:
        return None
    if name is None:
        return None
    path = Path(name).resolve()
    return path if path.is_relative_to(PACKAGE_ROOT) else None


def _module_file(module: str) -> Path | None:
    mod = sys.modules.get(module) or importlib.import_module(module)
    return _source(mod)


def kernel_sources() -> tuple[Path, ...]:
    """Every btsmc source file the batch kernels compile code or constants from, sorted."""
    todo: list[object] = []
    for module in KERNEL_MODULES:
        mod = importlib.import_module(module)
        todo.extend(v for v in vars(mod).values() if isinstance(v, Dispatcher))
    files: set[Path] = set()
    seen: set[int] = set()
    while todo:
        fn = todo.pop()
        py = fn.py_func if isinstance(fn, Dispatcher) else fn
        if not isinstance(py, FunctionType) or id(py) in seen:
            continue
        seen.add(id(py))
        path = _source(py)
        if path is None:
            continue
        files.add(path)
        imported = _imports_of(path)
        for name in set(_names(py.__code__)):
            value = py.__globals__.get(name)
            if isinstance(value, Dispatcher | FunctionType):
                todo.append(value)
            elif isinstance(value, ModuleType):
                mod_path = _source(value)
                if mod_path is not None:
                    files.add(mod_path)
            elif name in imported:  # a constant read from another module
                origin = _module_file(imported[name])
                if origin is not None:
                    files.add(origin)
    return tuple(sorted(files))


def cache_key(sources: tuple[Path, ...] | None = None) -> str:
    """The sha256 of the kernels' source files (names relative to btsmc/, and contents)."""
    digest = hashlib.sha256()
    for path in kernel_sources() if sources is None else sources:
        digest.update(str(path.relative_to(PACKAGE_ROOT)).encode())
        digest.update(b"\0")
        digest.update(path.read_bytes())
    return digest.hexdigest()


def _cache_dirs(source_dir: Path) -> list[Path]:
    """Where numba keeps the cache of the functions of `source_dir`: its __pycache__, or under
    NUMBA_CACHE_DIR."""
    dirs = [source_dir / "__pycache__"]
    user = os.environ.get("NUMBA_CACHE_DIR")
    if user:
        dirs.append(Path(user) / str(source_dir).lstrip(os.sep))
    return dirs


def package_stamps() -> dict[str, list[int]]:
    """{file: [mtime_ns, size]} of every Python source file of btsmc/ (names relative to it)."""
    stamps = {}
    for folder, dirs, files in os.walk(PACKAGE_ROOT):
        dirs[:] = [d for d in dirs if d != "__pycache__"]
        for name in files:
            if name.endswith(".py"):
                path = os.path.join(folder, name)
                st = os.stat(path)
                stamps[os.path.relpath(path, PACKAGE_ROOT)] = [st.st_mtime_ns, st.st_size]
    return stamps


def _memo_file() -> Path:
    return _cache_dirs(Path(__file__).resolve().parent)[-1] / MEMO


def _remembered(stamps: dict[str, list[int]]) -> tuple[tuple[Path, ...], str] | None:
    """The sources and key of the last derivation, if the package's files and the kernel
    modules are the same as then."""
    try:
        memo = json.loads(_memo_file().read_text(encoding="utf-8"))
        if memo["stamps"] != stamps or memo["modules"] != list(KERNEL_MODULES):
            return None
        return tuple(PACKAGE_ROOT / name for name in memo["sources"]), str(memo["key"])
    except (OSError, ValueError, KeyError, TypeError):
        return None


def _remember(stamps: dict[str, list[int]], sources: tuple[Path, ...], key: str) -> None:
    memo = {
        "stamps": stamps,
        "modules": list(KERNEL_MODULES),
        "sources": [str(p.relative_to(PACKAGE_ROOT)) for p in sources],
        "key": key,
    }
    try:
        _memo_file().parent.mkdir(parents=True, exist_ok=True)
        _memo_file().write_text(json.dumps(memo), encoding="utf-8")
    except OSError:  # a read-only install: derived again next time
        pass


def fresh_cache() -> str:
    """Drop the cached machine code of every kernel source wherever it was built at another
    key; returns the key."""
    stamps = package_stamps()
    known = _remembered(stamps)
    if known is None:
        sources = kernel_sources()
        stamp = cache_key(sources)
        _remember(stamps, sources, stamp)
    else:
        sources, stamp = known
    by_dir: dict[Path, list[str]] = {}
    for path in sources:
        by_dir.setdefault(path.parent, []).append(path.stem)
    for source_dir, stems in by_dir.items():
        for d in _cache_dirs(source_dir):
            mark = d / MARK
            try:
                if mark.is_file() and mark.read_text() == stamp:
                    continue
                if d.is_dir():
                    for stem in stems:
                        for f in d.glob(f"{stem}.*.nb[ic]"):
                            f.unlink(missing_ok=True)
                d.mkdir(parents=True, exist_ok=True)
                mark.write_text(stamp)
            except OSError:  # a read-only install: numba then keeps no cache there either
                pass
    return stamp
