"""The language server under test: the real server over stdio, driven by pytest-lsp.

`Session` wraps the client: open and edit documents, and wait (on the server's
notifications, never by sleeping) for the diagnostics of a given version.
"""

from __future__ import annotations

import asyncio
import shutil
from pathlib import Path

import pytest
import pytest_lsp
from lsprotocol import types as lsp
from pygls.protocol import default_converter
from pytest_lsp import ClientServerConfig, LanguageClient
from pytest_lsp.client import register_lsp_features
from pytest_lsp.protocol import LanguageClientProtocol

from clis import ABPLC

ROOT = Path(__file__).resolve().parents[2]
EXAMPLE = ROOT / "examples" / "lack_table"
TIMEOUT = 20.0


@pytest.fixture
def project(tmp_path: Path) -> Path:
    """A copy of the Lack example (blueprint and recipe) in a fresh directory."""
    for f in EXAMPLE.glob("*.abpl"):
        shutil.copy(f, tmp_path / f.name)
    return tmp_path


class Session:
    def __init__(self, client: LanguageClient, root: Path) -> None:
        self.client = client
        self.root = root
        self.versions: dict[str, int] = {}
        self.texts: dict[str, str] = {}
        self.published: list[lsp.PublishDiagnosticsParams] = []
        self.arrived = asyncio.Event()
        protocol = client.protocol
        handle = protocol._handle_notification

        def record(method, params):  # keep every publication (pytest-lsp keeps only the last per file)
            if method == lsp.TEXT_DOCUMENT_PUBLISH_DIAGNOSTICS:
                self.published.append(params)
                self.arrived.set()
            return handle(method, params)

        protocol._handle_notification = record

    def uri(self, name: str) -> str:
        return (self.root / name).as_uri()

    async def diagnostics(self, uri: str, version: int) -> list[lsp.Diagnostic]:
        """The diagnostics published for `uri` at `version` (waits for the notification)."""

        async def wait():
            while True:
                for p in self.published:
                    if p.uri == uri and p.version == version:
                        return list(p.diagnostics)
                self.arrived.clear()
                await self.arrived.wait()

        return await asyncio.wait_for(wait(), TIMEOUT)

    async def next_diagnostics(self, uri: str, after: int) -> list[lsp.Diagnostic]:
        """The first diagnostics published for `uri` after the first `after` publications (of any file)."""

        async def wait():
            while True:
                for p in self.published[after:]:
                    if p.uri == uri:
                        return list(p.diagnostics)
                self.arrived.clear()
                await self.arrived.wait()

        return await asyncio.wait_for(wait(), TIMEOUT)

    async def open(self, name: str, text: str | None = None) -> list[lsp.Diagnostic]:
        uri = self.uri(name)
        if text is None:
            text = (self.root / name).read_text(encoding="utf-8")
        self.versions[uri] = 1
        self.texts[uri] = text
        self.client.text_document_did_open(lsp.DidOpenTextDocumentParams(
            text_document=lsp.TextDocumentItem(uri=uri, language_id="abpl", version=1, text=text)))
        return await self.diagnostics(uri, 1)

    def edit(self, name: str, changes: list[lsp.TextDocumentContentChangeEvent]) -> int:
        uri = self.uri(name)
        self.versions[uri] += 1
        self.client.text_document_did_change(lsp.DidChangeTextDocumentParams(
            text_document=lsp.VersionedTextDocumentIdentifier(uri=uri, version=self.versions[uri]),
            content_changes=changes))
        return self.versions[uri]

    async def replace_all(self, name: str, text: str) -> list[lsp.Diagnostic]:
        version = self.edit(name, [lsp.TextDocumentContentChangeWholeDocument(text=text)])
        self.texts[self.uri(name)] = text
        return await self.diagnostics(self.uri(name), version)

    def position(self, name: str, needle: str, delta: int = 0, nth: int = 0) -> lsp.Position:
        """The position of the `nth` occurrence of `needle` in the open text (plus `delta` characters)."""
        text = self.texts[self.uri(name)]
        at = -1
        for _ in range(nth + 1):
            at = text.index(needle, at + 1)
        at += delta
        line = text.count("\n", 0, at)
        col = at - (text.rfind("\n", 0, at) + 1)
        return lsp.Position(line=line, character=col)

    def doc(self, name: str) -> lsp.TextDocumentIdentifier:
        return lsp.TextDocumentIdentifier(uri=self.uri(name))


class RawParamsProtocol(LanguageClientProtocol):
    """pytest-lsp's client protocol, which also sends parameters given as plain JSON (a dict,
    a list, or None for none) as they are, to test what the server does with parameters of the
    wrong shape: `client.protocol.send_request_async("textDocument/hover", {"position": ...})`."""

    def _serialize_message(self, data):
        params = getattr(data, "params", None)
        if (params is None or isinstance(params, (dict, list))) and hasattr(data, "method"):
            out = {"jsonrpc": data.jsonrpc, "method": data.method}
            if params is not None:
                out["params"] = params
            if hasattr(data, "id"):
                out["id"] = data.id
            return out
        return super()._serialize_message(data)


def make_client() -> LanguageClient:
    client = LanguageClient(protocol_cls=RawParamsProtocol, converter_factory=default_converter)
    register_lsp_features(client)
    return client


SERVER = ClientServerConfig(server_command=[*ABPLC, "lsp"], client_factory=make_client)


@pytest_lsp.fixture(config=SERVER)
async def client(lsp_client: LanguageClient, request):
    root = request.getfixturevalue("project")
    await lsp_client.initialize_session(lsp.InitializeParams(
        capabilities=lsp.ClientCapabilities(), root_uri=root.as_uri(),
        workspace_folders=[lsp.WorkspaceFolder(uri=root.as_uri(), name="project")]))
    yield
    await lsp_client.shutdown_session()


@pytest.fixture
def session(client, project) -> Session:
    return Session(client, project)
