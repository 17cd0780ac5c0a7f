"""`abplc lsp` (the installed entry point) is the same server as `python -m abpl.lsp`."""

from __future__ import annotations

import shutil
import sys
from pathlib import Path

import pytest
import pytest_lsp
from lsprotocol import types as lsp
from pytest_lsp import ClientServerConfig, LanguageClient

ABPLC = shutil.which("abplc", path=str(Path(sys.executable).parent)) or "abplc"
pytestmark = [pytest.mark.asyncio,
              pytest.mark.skipif(shutil.which(ABPLC) is None, reason="abplc is not installed")]


@pytest_lsp.fixture(config=ClientServerConfig(server_command=[ABPLC, "lsp"]))
async def abplc(lsp_client: LanguageClient):
    result = await lsp_client.initialize_session(lsp.InitializeParams(capabilities=lsp.ClientCapabilities()))
    assert result.server_info.name == "abpl-lsp"
    caps = result.capabilities
    assert caps.text_document_sync.change == lsp.TextDocumentSyncKind.Incremental
    assert caps.rename_provider.prepare_provider and caps.hover_provider and caps.semantic_tokens_provider
    yield
    await lsp_client.shutdown_session()


async def test_abplc_lsp_publishes_diagnostics(abplc, tmp_path):
    uri = (tmp_path / "a.abpl").as_uri()
    waiting = abplc.wait_for_notification(lsp.TEXT_DOCUMENT_PUBLISH_DIAGNOSTICS)
    abplc.text_document_did_open(lsp.DidOpenTextDocumentParams(
        text_document=lsp.TextDocumentItem(uri=uri, language_id="abpl", version=1, text="type A { property(bool) x; }\n")))
    params = await waiting
    assert params.uri == uri and params.version == 1
    assert [d.code for d in params.diagnostics] == ["E0202"]
