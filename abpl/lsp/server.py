"""The ABPL language server: pygls wiring only. Each handler turns protocol positions into
offsets, takes the latest `Document` snapshot and calls one feature function.

Messages come in through `transport` (framing, JSON-RPC envelopes) and `protocol` (the
lifecycle, parameter types), so a handler only ever sees well-typed parameters. A
handler that fails all the same is a bug: it is logged with its traceback and the
request is answered with an internal error (-32603), and the server goes on.
"""

from __future__ import annotations

import asyncio
import functools
import logging
import sys
import traceback
from typing import BinaryIO

from lsprotocol import types as lsp
from pygls.exceptions import FeatureRequestError, JsonRpcInternalError
from pygls.lsp.server import LanguageServer

from .convert import offset, path_of
from .features import (code_actions, completion, definition, diagnostics, folding, formatting, hover, rename,
                       semantic_tokens, signature, symbols)
from .protocol import AbplProtocol, strict_converter
from .transport import serve, stdin_chunks, stream_chunks
from .workspace import Debouncer, FileIndex, Workspace

log = logging.getLogger("abpl.lsp")

DEBOUNCE_SECONDS = 0.015  # coalesces bursts of changes; a compilation takes a few tens of ms


class AbplServer(LanguageServer):
    protocol: AbplProtocol

    def __init__(self, debounce: float = DEBOUNCE_SECONDS) -> None:
        super().__init__("abpl-lsp", "0.1.0", text_document_sync_kind=lsp.TextDocumentSyncKind.Incremental,
                         protocol_cls=AbplProtocol, converter_factory=strict_converter)
        self.docs = Workspace()
        self.debounce = Debouncer(debounce)
        self.disk = FileIndex()

    def roots(self) -> list[str]:
        ws = self.workspace
        out = [path_of(f.uri) for f in ws.folders.values()] if ws.folders else []
        if not out and ws.root_path:
            out = [ws.root_path]
        return out

    def publish(self, uri: str) -> None:
        """Publish the diagnostics of the latest version of `uri` (never of an older one)."""
        doc = self.docs.snapshot(uri)
        if doc is None or doc.version != self.docs.version(uri):
            return
        self.text_document_publish_diagnostics(
            lsp.PublishDiagnosticsParams(uri=uri, diagnostics=diagnostics.diagnostics(doc), version=doc.version))

    def warn(self, message: str) -> None:
        self.window_show_message(lsp.ShowMessageParams(type=lsp.MessageType.Warning, message=message))

    def report_server_error(self, error: Exception, source) -> None:
        """An error outside a request (a failed notification handler, a message that could not be
        sent): to the log and the client's log, never a pop-up. Failed requests are answered."""
        log.error("%s: %s", source.__name__, error)
        if source is not FeatureRequestError:
            self.window_log_message(lsp.LogMessageParams(type=lsp.MessageType.Error, message=f"abplc lsp: {error}"))

    # ------------------------------------------------------------ transports
    def start_io(self, stdin: BinaryIO | None = None, stdout: BinaryIO | None = None) -> int:
        """Serve over stdio until `exit` or the end of the input; the exit code (1: `exit` without `shutdown`)."""
        self.protocol.set_writer(_Stdout(stdout or sys.stdout.buffer))
        return self._run(serve(stdin_chunks(stdin or sys.stdin.buffer), self.protocol))

    def start_tcp(self, host: str, port: int) -> int:
        """Serve one client on host:port (for debugging); the exit code as for stdio."""

        async def one_client() -> int:
            done = asyncio.Event()
            code = 0

            async def connection(reader: asyncio.StreamReader, writer: asyncio.StreamWriter) -> None:
                nonlocal code
                self.protocol.set_writer(writer)
                try:
                    await serve(stream_chunks(reader), self.protocol)
                except SystemExit as exc:  # `exit`: inside asyncio's connection callback, so caught here
                    code = _exit_code(exc)
                finally:
                    done.set()

            server = await asyncio.start_server(connection, host, port)
            print(f"abplc lsp: listening on {host}:{port}", file=sys.stderr, flush=True)  # ready for the client
            async with server:
                await done.wait()
            return code

        return self._run(one_client())

    def _run(self, main) -> int:
        try:
            return asyncio.run(main) or 0
        except SystemExit as exc:  # the `exit` notification
            return _exit_code(exc)
        except (BrokenPipeError, ConnectionError) as exc:
            log.error("the connection to the client is lost: %s", exc)
            return 1


def _exit_code(exc: SystemExit) -> int:
    return exc.code if isinstance(exc.code, int) else 0


class _Stdout:
    """The writer pygls sends through. `close` (on `exit`) only flushes: the stream stays open
    for whatever runs after the server (the process' own exit closes it)."""

    def __init__(self, stream: BinaryIO) -> None:
        self.stream = stream

    def write(self, data: bytes) -> None:
        self.stream.write(data)
        self.stream.flush()

    def close(self) -> None:
        self.stream.flush()


def _handler(method: str, fn):
    """A feature handler that logs its own failure (with the traceback) and reports it as an internal error."""

    @functools.wraps(fn)
    def handler(ls, params):
        try:
            return fn(ls, params)
        except Exception as exc:
            log.error("%s failed:\n%s", method, traceback.format_exc())
            raise JsonRpcInternalError(f"internal error in abplc lsp while handling `{method}`: "
                                       f"{type(exc).__name__}: {exc} (the traceback is in the server's log)") from exc

    return handler


def _readable(ls: AbplServer, uri: str):
    """The latest snapshot of an open document for a feature request; None if it is not open, or
    too large to be read (its only answer is its diagnostic, E0604: features would read it whole)."""
    doc = ls.docs.snapshot(uri)
    return doc if doc is not None and not doc.too_large else None


def _at(ls: AbplServer, params):
    """(document, offset) of a text-document-position request."""
    doc = _readable(ls, params.text_document.uri)
    if doc is None:
        return None, 0
    return doc, offset(doc.source, params.position)


def create_server(debounce: float = DEBOUNCE_SECONDS) -> AbplServer:
    server = AbplServer(debounce)

    def feature(method: str, options=None):
        def register(fn):
            server.feature(method, options)(_handler(method, fn))
            return fn

        return register

    # ------------------------------------------------------------------ sync
    @feature(lsp.TEXT_DOCUMENT_DID_OPEN)
    def did_open(ls: AbplServer, params: lsp.DidOpenTextDocumentParams):
        item = params.text_document
        dependents = ls.docs.dependents(item.uri)
        ls.docs.open(item.uri, item.version, item.text)
        ls.publish(item.uri)
        for other in dependents:
            ls.debounce.schedule(other, _publisher(ls, other))

    @feature(lsp.TEXT_DOCUMENT_DID_CHANGE)
    def did_change(ls: AbplServer, params: lsp.DidChangeTextDocumentParams):
        uri = params.text_document.uri
        dependents = ls.docs.dependents(uri)
        ls.docs.change(uri, params.text_document.version, params.content_changes)
        for target in [uri, *dependents]:
            ls.debounce.schedule(target, _publisher(ls, target))

    @feature(lsp.WORKSPACE_DID_CHANGE_WATCHED_FILES)
    def did_change_files(ls: AbplServer, params: lsp.DidChangeWatchedFilesParams):
        ls.docs.invalidate()  # a file on disk that some program reads may have changed
        for uri in sorted(ls.docs.files):
            ls.debounce.schedule(uri, _publisher(ls, uri))

    @feature(lsp.TEXT_DOCUMENT_DID_CLOSE)
    def did_close(ls: AbplServer, params: lsp.DidCloseTextDocumentParams):
        uri = params.text_document.uri
        dependents = ls.docs.dependents(uri)
        ls.debounce.cancel(uri)
        ls.docs.close(uri)
        ls.text_document_publish_diagnostics(lsp.PublishDiagnosticsParams(uri=uri, diagnostics=[]))
        for other in dependents:  # they read the file from disk again
            ls.debounce.schedule(other, _publisher(ls, other))

    # -------------------------------------------------------------- features
    @feature(lsp.TEXT_DOCUMENT_HOVER)
    def on_hover(ls: AbplServer, params: lsp.HoverParams):
        doc, at = _at(ls, params)
        return hover.hover(doc, at) if doc else None

    @feature(lsp.TEXT_DOCUMENT_DEFINITION)
    def on_definition(ls: AbplServer, params: lsp.DefinitionParams):
        doc, at = _at(ls, params)
        return definition.definition(doc, at) if doc else []

    @feature(lsp.TEXT_DOCUMENT_REFERENCES)
    def on_references(ls: AbplServer, params: lsp.ReferenceParams):
        doc, at = _at(ls, params)
        return definition.references(doc, at, params.context.include_declaration) if doc else []

    @feature(lsp.TEXT_DOCUMENT_DOCUMENT_HIGHLIGHT)
    def on_highlight(ls: AbplServer, params: lsp.DocumentHighlightParams):
        doc, at = _at(ls, params)
        return definition.highlights(doc, at) if doc else []

    @feature(lsp.TEXT_DOCUMENT_PREPARE_RENAME)
    def on_prepare_rename(ls: AbplServer, params: lsp.PrepareRenameParams):
        doc, at = _at(ls, params)
        if doc is None:
            return None
        try:
            return rename.prepare_rename(doc, at)
        except rename.RenameError as exc:
            ls.warn(str(exc))
            return None

    @feature(lsp.TEXT_DOCUMENT_RENAME)  # with prepareRename when the client supports it (pygls decides)
    def on_rename(ls: AbplServer, params: lsp.RenameParams):
        doc, at = _at(ls, params)
        if doc is None:
            return None
        others = [d for d in ls.docs.documents() if d.uri != doc.uri and not d.too_large]
        try:
            return rename.rename(doc, at, params.new_name, others)
        except rename.RenameError as exc:
            ls.warn(str(exc))
            return None

    @feature(lsp.TEXT_DOCUMENT_COMPLETION, lsp.CompletionOptions(trigger_characters=[".", "(", ","]))
    def on_completion(ls: AbplServer, params: lsp.CompletionParams):
        doc, at = _at(ls, params)
        if doc is None:
            return []
        return lsp.CompletionList(is_incomplete=False, items=completion.complete(doc, at))

    @feature(lsp.TEXT_DOCUMENT_SIGNATURE_HELP, lsp.SignatureHelpOptions(trigger_characters=["(", ","]))
    def on_signature(ls: AbplServer, params: lsp.SignatureHelpParams):
        doc, at = _at(ls, params)
        return signature.signature_help(doc, at) if doc else None

    @feature(lsp.TEXT_DOCUMENT_DOCUMENT_SYMBOL)
    def on_document_symbols(ls: AbplServer, params: lsp.DocumentSymbolParams):
        doc = _readable(ls, params.text_document.uri)
        return symbols.document_symbols(doc.module, doc.source) if doc else []

    @feature(lsp.WORKSPACE_SYMBOL)
    def on_workspace_symbols(ls: AbplServer, params: lsp.WorkspaceSymbolParams):
        files, seen = [], set()
        for doc in ls.docs.documents():
            if doc.too_large:
                continue
            files.append((doc.path, doc.module, doc.source))
            seen.add(doc.path)
        for path in ls.disk.files(ls.roots()):
            if path in seen:
                continue
            parsed = ls.disk.parsed(path)
            if parsed is not None:
                files.append((path, parsed[0], parsed[1]))
        return symbols.workspace_symbols(files, params.query)

    @feature(lsp.TEXT_DOCUMENT_SEMANTIC_TOKENS_FULL,
             lsp.SemanticTokensLegend(token_types=semantic_tokens.TOKEN_TYPES, token_modifiers=semantic_tokens.TOKEN_MODIFIERS))
    def on_semantic_tokens(ls: AbplServer, params: lsp.SemanticTokensParams):
        doc = _readable(ls, params.text_document.uri)
        return lsp.SemanticTokens(data=semantic_tokens.semantic_tokens(doc) if doc else [])

    @feature(lsp.TEXT_DOCUMENT_FOLDING_RANGE)
    def on_folding(ls: AbplServer, params: lsp.FoldingRangeParams):
        doc = _readable(ls, params.text_document.uri)
        return folding.folding_ranges(doc.module) if doc else []

    @feature(lsp.TEXT_DOCUMENT_FORMATTING)
    def on_formatting(ls: AbplServer, params: lsp.DocumentFormattingParams):
        doc = _readable(ls, params.text_document.uri)
        return formatting.format_document(doc) if doc else []

    @feature(lsp.TEXT_DOCUMENT_CODE_ACTION, lsp.CodeActionOptions(code_action_kinds=[lsp.CodeActionKind.QuickFix]))
    def on_code_action(ls: AbplServer, params: lsp.CodeActionParams):
        doc = _readable(ls, params.text_document.uri)
        if doc is None:
            return []
        start, end = sorted((offset(doc.source, params.range.start), offset(doc.source, params.range.end)))
        return code_actions.code_actions(doc, start, end)  # a range given end first is the same range

    return server


def _publisher(ls: AbplServer, uri: str):
    async def job() -> None:
        try:
            ls.publish(uri)
        except Exception as exc:  # a bug: logged, and the next change publishes again
            log.error("publishing diagnostics of %s failed:\n%s", uri, traceback.format_exc())
            ls.report_server_error(exc, JsonRpcInternalError)

    return job
