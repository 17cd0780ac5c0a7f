"""The ABPL language server: pygls wiring only. Each handler turns protocol positions into
offsets, takes the latest `Document` snapshot and calls one feature function.

Every handler is wrapped: an exception is logged and answered with an empty result,
so no input can bring the server down.
"""

from __future__ import annotations

import functools
import logging
import traceback

from lsprotocol import types as lsp
from pygls.server import LanguageServer

from .convert import offset, path_of
from .features import (code_actions, completion, definition, diagnostics, folding, formatting, hover, rename,
                       semantic_tokens, signature, symbols)
from .workspace import Debouncer, FileIndex, Workspace

log = logging.getLogger("abpl.lsp")

DEBOUNCE_SECONDS = 0.015  # coalesces bursts of changes; a compilation takes a few tens of ms


class AbplServer(LanguageServer):
    def __init__(self, debounce: float = DEBOUNCE_SECONDS) -> None:
        super().__init__("abpl-lsp", "0.1.0", text_document_sync_kind=lsp.TextDocumentSyncKind.Incremental)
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
        self.publish_diagnostics(uri, diagnostics.diagnostics(doc), version=doc.version)


def _safe(default):
    def wrap(fn):
        @functools.wraps(fn)
        def handler(ls, params):
            try:
                return fn(ls, params)
            except Exception:  # the server must survive any input
                log.error("%s failed:\n%s", fn.__name__, traceback.format_exc())
                return default() if callable(default) else default

        return handler

    return wrap


def _at(ls: AbplServer, params):
    """(document, offset) of a text-document-position request."""
    doc = ls.docs.snapshot(params.text_document.uri)
    if doc is None:
        return None, 0
    return doc, offset(doc.source, params.position)


def create_server(debounce: float = DEBOUNCE_SECONDS) -> AbplServer:
    server = AbplServer(debounce)

    # ------------------------------------------------------------------ sync
    @server.feature(lsp.TEXT_DOCUMENT_DID_OPEN)
    @_safe(None)
    def did_open(ls: AbplServer, params: lsp.DidOpenTextDocumentParams):
        item = params.text_document
        dependents = ls.docs.dependents(item.uri)
        ls.docs.open(item.uri, item.version, item.text)
        ls.publish(item.uri)
        for other in dependents:
            ls.debounce.schedule(other, _publisher(ls, other))

    @server.feature(lsp.TEXT_DOCUMENT_DID_CHANGE)
    @_safe(None)
    def did_change(ls: AbplServer, params: lsp.DidChangeTextDocumentParams):
        uri = params.text_document.uri
        dependents = ls.docs.dependents(uri)
        ls.docs.change(uri, params.text_document.version, params.content_changes)
        for target in [uri, *dependents]:
            ls.debounce.schedule(target, _publisher(ls, target))

    @server.feature(lsp.WORKSPACE_DID_CHANGE_WATCHED_FILES)
    @_safe(None)
    def did_change_files(ls: AbplServer, params: lsp.DidChangeWatchedFilesParams):
        ls.docs.invalidate()  # a file on disk that some program reads may have changed
        for uri in sorted(ls.docs.files):
            ls.debounce.schedule(uri, _publisher(ls, uri))

    @server.feature(lsp.TEXT_DOCUMENT_DID_CLOSE)
    @_safe(None)
    def did_close(ls: AbplServer, params: lsp.DidCloseTextDocumentParams):
        uri = params.text_document.uri
        dependents = ls.docs.dependents(uri)
        ls.debounce.cancel(uri)
        ls.docs.close(uri)
        ls.publish_diagnostics(uri, [])
        for other in dependents:  # they read the file from disk again
            ls.debounce.schedule(other, _publisher(ls, other))

    # -------------------------------------------------------------- features
    @server.feature(lsp.TEXT_DOCUMENT_HOVER)
    @_safe(None)
    def on_hover(ls: AbplServer, params: lsp.HoverParams):
        doc, at = _at(ls, params)
        return hover.hover(doc, at) if doc else None

    @server.feature(lsp.TEXT_DOCUMENT_DEFINITION)
    @_safe(list)
    def on_definition(ls: AbplServer, params: lsp.DefinitionParams):
        doc, at = _at(ls, params)
        return definition.definition(doc, at) if doc else []

    @server.feature(lsp.TEXT_DOCUMENT_REFERENCES)
    @_safe(list)
    def on_references(ls: AbplServer, params: lsp.ReferenceParams):
        doc, at = _at(ls, params)
        return definition.references(doc, at, params.context.include_declaration) if doc else []

    @server.feature(lsp.TEXT_DOCUMENT_DOCUMENT_HIGHLIGHT)
    @_safe(list)
    def on_highlight(ls: AbplServer, params: lsp.DocumentHighlightParams):
        doc, at = _at(ls, params)
        return definition.highlights(doc, at) if doc else []

    @server.feature(lsp.TEXT_DOCUMENT_PREPARE_RENAME)
    @_safe(None)
    def on_prepare_rename(ls: AbplServer, params: lsp.PrepareRenameParams):
        doc, at = _at(ls, params)
        if doc is None:
            return None
        try:
            return rename.prepare_rename(doc, at)
        except rename.RenameError as exc:
            ls.show_message(str(exc), lsp.MessageType.Warning)
            return None

    @server.feature(lsp.TEXT_DOCUMENT_RENAME, lsp.RenameOptions(prepare_provider=True))
    @_safe(None)
    def on_rename(ls: AbplServer, params: lsp.RenameParams):
        doc, at = _at(ls, params)
        if doc is None:
            return None
        others = [d for d in ls.docs.documents() if d.uri != doc.uri]
        try:
            return rename.rename(doc, at, params.new_name, others)
        except rename.RenameError as exc:
            ls.show_message(str(exc), lsp.MessageType.Warning)
            return None

    @server.feature(lsp.TEXT_DOCUMENT_COMPLETION, lsp.CompletionOptions(trigger_characters=[".", "(", ","]))
    @_safe(list)
    def on_completion(ls: AbplServer, params: lsp.CompletionParams):
        doc, at = _at(ls, params)
        if doc is None:
            return []
        return lsp.CompletionList(is_incomplete=False, items=completion.complete(doc, at))

    @server.feature(lsp.TEXT_DOCUMENT_SIGNATURE_HELP, lsp.SignatureHelpOptions(trigger_characters=["(", ","]))
    @_safe(None)
    def on_signature(ls: AbplServer, params: lsp.SignatureHelpParams):
        doc, at = _at(ls, params)
        return signature.signature_help(doc, at) if doc else None

    @server.feature(lsp.TEXT_DOCUMENT_DOCUMENT_SYMBOL)
    @_safe(list)
    def on_document_symbols(ls: AbplServer, params: lsp.DocumentSymbolParams):
        doc = ls.docs.snapshot(params.text_document.uri)
        return symbols.document_symbols(doc.module, doc.source) if doc else []

    @server.feature(lsp.WORKSPACE_SYMBOL)
    @_safe(list)
    def on_workspace_symbols(ls: AbplServer, params: lsp.WorkspaceSymbolParams):
        files, seen = [], set()
        for doc in ls.docs.documents():
            files.append((doc.path, doc.module, doc.source))
            seen.add(doc.path)
        for path in ls.disk.files(ls.roots()):
            if path in seen:
                continue
            parsed = ls.disk.parsed(path)
            if parsed is not None:
                files.append((path, parsed[0], parsed[1]))
        return symbols.workspace_symbols(files, params.query)

    @server.feature(
        lsp.TEXT_DOCUMENT_SEMANTIC_TOKENS_FULL,
        lsp.SemanticTokensLegend(token_types=semantic_tokens.TOKEN_TYPES, token_modifiers=semantic_tokens.TOKEN_MODIFIERS),
    )
    @_safe(lambda: lsp.SemanticTokens(data=[]))
    def on_semantic_tokens(ls: AbplServer, params: lsp.SemanticTokensParams):
        doc = ls.docs.snapshot(params.text_document.uri)
        return lsp.SemanticTokens(data=semantic_tokens.semantic_tokens(doc) if doc else [])

    @server.feature(lsp.TEXT_DOCUMENT_FOLDING_RANGE)
    @_safe(list)
    def on_folding(ls: AbplServer, params: lsp.FoldingRangeParams):
        doc = ls.docs.snapshot(params.text_document.uri)
        return folding.folding_ranges(doc.module) if doc else []

    @server.feature(lsp.TEXT_DOCUMENT_FORMATTING)
    @_safe(list)
    def on_formatting(ls: AbplServer, params: lsp.DocumentFormattingParams):
        doc = ls.docs.snapshot(params.text_document.uri)
        if doc is None:
            return []
        try:
            return formatting.format_document(doc)
        except formatting.FormatterUnavailable as exc:
            ls.show_message(str(exc), lsp.MessageType.Warning)
            return []

    @server.feature(lsp.TEXT_DOCUMENT_CODE_ACTION, lsp.CodeActionOptions(code_action_kinds=[lsp.CodeActionKind.QuickFix]))
    @_safe(list)
    def on_code_action(ls: AbplServer, params: lsp.CodeActionParams):
        doc = ls.docs.snapshot(params.text_document.uri)
        if doc is None:
            return []
        start = offset(doc.source, params.range.start)
        end = offset(doc.source, params.range.end)
        return code_actions.code_actions(doc, start, end)

    return server


def _publisher(ls: AbplServer, uri: str):
    async def job() -> None:
        try:
            ls.publish(uri)
        except Exception:
            log.error("publishing diagnostics failed:\n%s", traceback.format_exc())

    return job
