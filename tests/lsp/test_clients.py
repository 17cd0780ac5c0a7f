"""The server with the capabilities that real editors announce (pytest-lsp ships them:
Neovim 0.10, VS Code 1.65, Emacs 29's Eglot): UTF-16 columns whatever the client prefers,
rename with or without prepareRename, and answers that respect what each client says it
supports (pytest-lsp's checks warn otherwise; here a warning is an error)."""

from __future__ import annotations

import pytest
import pytest_lsp
from lsprotocol import types as lsp
from pytest_lsp import LanguageClient, client_capabilities

from conftest import SERVER

pytestmark = [pytest.mark.asyncio, pytest.mark.filterwarnings("error::pytest_lsp.checks.LspSpecificationWarning")]

TEXT = "// \U0001F600\ntype A { property(bool) x = True; }\nobject a(A) { y\U0001F600 = True; }\naction go(p(A)) {\n  pre { p.x == True; }\n  post { p.x = False; }\n}\n"


@pytest_lsp.fixture(config=SERVER, params=["neovim@v0.10.0", "visual-studio-code", "emacs"])
async def editor(lsp_client: LanguageClient, request):
    capabilities = client_capabilities(request.param)
    result = await lsp_client.initialize_session(lsp.InitializeParams(capabilities=capabilities))
    lsp_client.initialize_result = result
    yield
    await lsp_client.shutdown_session()


async def test_editors_get_utf16_columns_and_every_feature(editor, tmp_path):
    client = editor
    caps = client.initialize_result.capabilities
    assert caps.position_encoding == lsp.PositionEncodingKind.Utf16
    uri = (tmp_path / "a.abpl").as_uri()
    waiting = client.wait_for_notification(lsp.TEXT_DOCUMENT_PUBLISH_DIAGNOSTICS)
    client.text_document_did_open(lsp.DidOpenTextDocumentParams(
        text_document=lsp.TextDocumentItem(uri=uri, language_id="abpl", version=1, text=TEXT)))
    published = await waiting
    d = next(d for d in published.diagnostics if d.code == "E0002")
    assert (d.range.start.line, d.range.start.character, d.range.end.character) == (2, 15, 17)  # 😀: two units
    doc = lsp.TextDocumentIdentifier(uri=uri)
    px = lsp.Position(line=4, character=len("  pre { p."))
    hover = await client.text_document_hover_async(lsp.HoverParams(text_document=doc, position=px))
    assert "property(bool) x = True" in hover.contents.value
    items = await client.text_document_completion_async(lsp.CompletionParams(text_document=doc, position=px))
    assert "x" in [i.label for i in items.items]
    if caps.rename_provider is True:  # a client without prepareSupport (Eglot)
        assert not client.capabilities.text_document.rename.prepare_support
    else:
        prep = await client.text_document_prepare_rename_async(lsp.PrepareRenameParams(text_document=doc, position=px))
        assert prep.placeholder == "x"
    edit = await client.text_document_rename_async(lsp.RenameParams(text_document=doc, position=px, new_name="flag"))
    assert len(edit.changes[uri]) == 3
    assert await client.text_document_document_symbol_async(lsp.DocumentSymbolParams(text_document=doc))
    assert (await client.text_document_semantic_tokens_full_async(lsp.SemanticTokensParams(text_document=doc))).data
    assert await client.text_document_folding_range_async(lsp.FoldingRangeParams(text_document=doc))
    sig = await client.text_document_signature_help_async(lsp.SignatureHelpParams(text_document=doc, position=px))
    assert sig is None
