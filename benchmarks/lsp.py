"""Language-server benchmark: latency of diagnostics after a change, of completion and of hover,
on a generated 2,000-line document, through the real server over stdio.

    .venv/bin/python benchmarks/lsp.py [--lines 2000] [--repeat 20] [--server "CMD ARGS"]

Measured from the client's side (time.perf_counter around JSON-RPC over pipes):
- diagnostics: from sending `didChange` (an edit that changes the diagnostics)
  to receiving `publishDiagnostics` for that version (includes the server's debounce);
- completion / hover, steady: a request on a version already compiled;
- completion after edit: typing `.` and asking for completion at once (the server
  compiles the new version before answering: it never answers from an older one);
- request round trip: a hover on a document that is not open (null at once): reading,
  checking, dispatching and answering one message, without the compiler.

`--server` runs another build of the server (e.g. an older checkout, for an A/B:
`--server "env --chdir=/tmp/old PYTHONPATH=/tmp/old /tmp/old-venv/bin/python -m abpl.lsp"`;
`--chdir`: `python -m` looks in the current folder first).
"""

from __future__ import annotations

import argparse
import asyncio
import os
import shlex
import statistics
import sys
import tempfile
import time
from pathlib import Path

from lsprotocol import types as lsp
from pygls.lsp.client import LanguageClient

ROOT = Path(__file__).resolve().parents[1]


def generate(lines: int) -> str:
    out = ["type Spot {", "  property(Object) attached_to = None;", "}", ""]
    i = 0
    while len(out) < lines - 2:
        out += [
            f"// Part number {i}.", f"type Part{i} {{", "  group hole(Spot) [4] {}", "  property(bool) flipped = False;",
            "  object arm { property(Object) holding = None; }", "}", f"object part{i}(Part{i}) {{}}",
            f"action work{i}(p(Part{i}), q(Spot)) {{", "  pre {", "    p.arm.holding == None;",
            "    p.hole[0].attached_to == None;", "  }", "  post {", "    p.arm.holding = q;", "    p.flipped = True;", "  }",
            "}", "",
        ]
        i += 1
    out.append("goal done(x(Part0)) { x.flipped == True; }")
    return "\n".join(out) + "\n"


class Client(LanguageClient):
    def __init__(self) -> None:
        super().__init__("abpl-bench", "1")
        self.published: dict[tuple[str, int], float] = {}
        self.event = asyncio.Event()

        @self.feature(lsp.TEXT_DOCUMENT_PUBLISH_DIAGNOSTICS)
        def on_diagnostics(params: lsp.PublishDiagnosticsParams) -> None:
            self.published[(params.uri, params.version)] = time.perf_counter()
            self.event.set()

    async def wait_published(self, uri: str, version: int) -> float:
        while (uri, version) not in self.published:
            self.event.clear()
            await asyncio.wait_for(self.event.wait(), 30)
        return self.published[(uri, version)]


def stats(samples: list[float]) -> tuple[float, float, float]:
    ms = sorted(s * 1000 for s in samples)
    return statistics.median(ms), ms[int(0.9 * (len(ms) - 1))], ms[-1]


async def run(lines: int, repeat: int, server: list[str]) -> list[tuple[str, list[float]]]:
    folder = Path(tempfile.mkdtemp(prefix="abpl-lsp-bench-"))
    path = folder / "big.abpl"
    text = generate(lines)
    path.write_text(text)
    uri = path.as_uri()
    client = Client()
    await client.start_io(*server)
    await client.initialize_async(lsp.InitializeParams(capabilities=lsp.ClientCapabilities(), root_uri=folder.as_uri()))
    client.initialized(lsp.InitializedParams())
    client.text_document_did_open(lsp.DidOpenTextDocumentParams(
        text_document=lsp.TextDocumentItem(uri=uri, language_id="abpl", version=1, text=text)))
    await client.wait_published(uri, 1)
    version = 1
    doc = lsp.TextDocumentIdentifier(uri=uri)
    target_line = text.splitlines().index("    p.arm.holding == None;", len(text.splitlines()) // 2)

    def edit(line: int, start: int, end: int, new: str) -> int:
        nonlocal version
        version += 1
        client.text_document_did_change(lsp.DidChangeTextDocumentParams(
            text_document=lsp.VersionedTextDocumentIdentifier(uri=uri, version=version),
            content_changes=[lsp.TextDocumentContentChangePartial(
                range=lsp.Range(start=lsp.Position(line=line, character=start), end=lsp.Position(line=line, character=end)),
                text=new)]))
        return version

    diag, comp, hov, comp_edit = [], [], [], []
    col = len("    p.arm.")
    for i in range(repeat):
        # break `holding` into `holdingx` and back: each edit changes the diagnostics
        t0 = time.perf_counter()
        v = edit(target_line, col + 7, col + 7, "x")
        diag.append(await client.wait_published(uri, v) - t0)
        t0 = time.perf_counter()
        v = edit(target_line, col + 7, col + 8, "")
        diag.append(await client.wait_published(uri, v) - t0)
        pos = lsp.Position(line=target_line, character=col)
        t0 = time.perf_counter()
        result = await client.text_document_completion_async(lsp.CompletionParams(text_document=doc, position=pos))
        comp.append(time.perf_counter() - t0)
        assert [i.label for i in result.items] == ["holding"], result
        t0 = time.perf_counter()
        h = await client.text_document_hover_async(lsp.HoverParams(text_document=doc, position=lsp.Position(line=target_line, character=col + 2)))
        hov.append(time.perf_counter() - t0)
        assert h is not None and "holding" in h.contents.value
    # typing a new `p.` on an empty line, then completion at once
    empty = target_line + 4  # the line `    p.arm.holding = q;`: type `p.` at its start
    for i in range(repeat):
        edit(empty, 4, 4, "p.")
        t0 = time.perf_counter()
        result = await client.text_document_completion_async(lsp.CompletionParams(
            text_document=doc, position=lsp.Position(line=empty, character=6)))
        comp_edit.append(time.perf_counter() - t0)
        assert {"arm", "flipped", "hole"} <= {i.label for i in result.items}, result
        await client.wait_published(uri, edit(empty, 4, 6, ""))
    ghost = lsp.TextDocumentIdentifier(uri=(folder / "not-open.abpl").as_uri())
    trip = []
    for i in range(repeat * 10):
        t0 = time.perf_counter()
        assert await client.text_document_hover_async(lsp.HoverParams(
            text_document=ghost, position=lsp.Position(line=0, character=0))) is None
        trip.append(time.perf_counter() - t0)
    await client.shutdown_async(None)
    client.exit(None)
    await client.stop()
    return [
        ("diagnostics after a change", diag),
        ("completion (steady)", comp),
        ("hover (steady)", hov),
        ("completion right after typing `.`", comp_edit),
        ("request round trip (no compilation)", trip),
    ]


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--lines", type=int, default=2000)
    parser.add_argument("--repeat", type=int, default=20)
    parser.add_argument("--server", default=None, help="the command that starts the server (default: this Python, -m abpl.lsp)")
    args = parser.parse_args()
    server = shlex.split(args.server) if args.server else [sys.executable, "-m", "abpl.lsp"]
    load_before = os.getloadavg()[0]
    rows = asyncio.run(run(args.lines, args.repeat, server))
    print(f"Language server, {args.lines}-line document, {args.repeat} rounds (ms); "
          f"load average {load_before:.1f} → {os.getloadavg()[0]:.1f} on {os.cpu_count()} CPUs")
    print(f"| {'measure':<36} | {'median':>7} | {'p90':>7} | {'max':>7} | samples |")
    print(f"|{'-' * 38}|{'-' * 9}|{'-' * 9}|{'-' * 9}|---------|")
    for name, samples in rows:
        med, p90, mx = stats(samples)
        print(f"| {name:<36} | {med:7.1f} | {p90:7.1f} | {mx:7.1f} | {len(samples):7d} |")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
