"""Loading a program: the files named together, and everything they import.

`import name;` brings in stdlib/name.abpl (shipped in the package);
`import "relative/path.abpl";` a file relative to the importing one.
Each file is loaded once; modules come out imports-first, in a stable order.
"""

from __future__ import annotations

import os
from collections.abc import Callable, MutableMapping
from dataclasses import dataclass
from importlib import resources
from pathlib import Path

from ..diagnostics import codes
from ..diagnostics.diagnostic import DiagnosticSink, Label
from ..diagnostics.span import SourceFile
from ..diagnostics.suggest import did_you_mean
from ..syntax import ast
from ..syntax.incremental import reparse
from ..syntax.parser import ParseResult, parse
from ..syntax.source_text import SourceError, read_source

Reader = Callable[[str], str]  # path → text; raises OSError or SourceError if unreadable
# path → the last parse of that file: reused if the text is the same, else the base of an
# incremental parse (abpl.syntax.incremental), then replaced by the new parse.
ParseCache = MutableMapping[str, ParseResult]


def stdlib_dir() -> Path:
    try:
        return Path(str(resources.files("abpl.stdlib")))
    except ModuleNotFoundError:  # running from a source tree
        return Path(__file__).resolve().parents[2] / "stdlib"


def stdlib_modules() -> list[str]:
    return sorted(p.stem for p in stdlib_dir().glob("*.abpl"))


def read_disk(path: str) -> str:
    """The text of a file: UTF-8 (a byte-order mark is dropped), at most MAX_SOURCE_BYTES."""
    return read_source(path)


@dataclass(frozen=True)
class Loaded:
    modules: tuple[ast.Module, ...]
    sources: dict[str, SourceFile]


def load_program(paths: list[str], sink: DiagnosticSink, read: Reader = read_disk,
                 parse_cache: ParseCache | None = None) -> Loaded:
    """Every file of the program, parsed (with `parse_cache`, only what changed is parsed again)."""
    modules: list[ast.Module] = []
    sources: dict[str, SourceFile] = {}
    state: dict[str, str] = {}  # path → "loading" | "done"

    def key(path: str) -> str:
        return os.path.normpath(path)

    def load(path: str, via: ast.Import | None, via_file: str | None, stack: list[tuple[str, ast.Import | None]]) -> None:
        k = key(path)
        if state.get(k) == "done":
            return
        if state.get(k) == "loading":
            chain = " → ".join(os.path.basename(p) for p, _ in stack[[p for p, _ in stack].index(k):]) + f" → {os.path.basename(k)}"
            sink.error(codes.IMPORT_CYCLE, f"import cycle: {chain}", via.span, "this import closes the cycle",
                       help="move what both files need into a third file that both import")
            return
        try:
            if "\0" in path:
                raise SourceError("the path contains a NUL character")
            text = read(path)
        except (OSError, UnicodeDecodeError, SourceError) as exc:
            _unreadable(path, via, exc, sink, sources)
            state[k] = "done"
            return
        state[k] = "loading"
        if parse_cache is None:
            result = parse(text, path)
        else:
            result = reparse(parse_cache.get(path), text, path)
            parse_cache[path] = result
        sources[path] = result.source
        sink.extend(result.diagnostics)
        stack.append((k, via))
        for item in result.module.items:
            if isinstance(item, ast.Import):
                target = resolve_import(item, path)
                if target is None:
                    sink.error(codes.IMPORT_NOT_FOUND, f"no standard module `{item.target}`", item.span,
                               "not in the standard library",
                               help=did_you_mean(item.target, stdlib_modules()) or
                               f"standard modules: {', '.join(stdlib_modules())}; import a file with `import \"path.abpl\";`")
                    continue
                load(target, item, path, stack)
        stack.pop()
        state[k] = "done"
        modules.append(result.module)

    for path in paths:
        load(path, None, None, [])
    del load  # the recursive closure refers to itself: break the cycle (freed at once, not by the GC)
    return Loaded(tuple(modules), sources)


def _unreadable(path: str, via: ast.Import | None, exc: Exception, sink: DiagnosticSink,
                sources: dict[str, SourceFile]) -> None:
    """The diagnostic for a file that cannot be read: at the byte that is not UTF-8, else
    at the `import` that names the file, else at the start of the file named on the command line."""
    if isinstance(exc, UnicodeDecodeError):  # from a reader that decodes itself
        exc = SourceError(f"not UTF-8 text (byte 0x{exc.object[exc.start]:02x} at offset {exc.start})")
    if isinstance(exc, SourceError):
        reason = exc.reason
    else:
        reason = exc.strerror if exc.strerror else str(exc)
        if isinstance(exc, IsADirectoryError) or os.path.isdir(path):
            reason = "it is a directory, not a file"
    code = codes.FILE_TOO_LARGE if isinstance(exc, SourceError) and exc.too_large else None
    if isinstance(exc, SourceError) and exc.text is not None:
        source = SourceFile(path, exc.text)
        sources[path] = source
        sink.error(codes.FILE_UNREADABLE, f"cannot read `{path}`: {reason}", source.span(exc.offset, exc.offset + 1),
                   "not UTF-8", secondary=[Label(via.span, "imported here")] if via is not None else [],
                   help="save the file as UTF-8 text")
    elif via is not None:
        sink.error(code or codes.IMPORT_NOT_FOUND, f"cannot import `{via.target}`: {reason}", via.span,
                   f"looked for {path}")
    else:
        sink.error(code or codes.FILE_UNREADABLE, f"cannot read `{path}`: {reason}", SourceFile(path, "").span(0, 0))


def resolve_import(item: ast.Import, importer: str) -> str | None:
    if item.is_path:
        return os.path.normpath(os.path.join(os.path.dirname(importer), item.target))
    candidate = stdlib_dir() / f"{item.target}.abpl"
    return str(candidate) if candidate.is_file() else None
