"""The diagnostics of a document: the compiler's, for that file, in protocol form."""

from __future__ import annotations

from lsprotocol import types as lsp

from ..convert import to_diagnostic
from ..document import Document


def diagnostics(doc: Document) -> list[lsp.Diagnostic]:
    return [
        to_diagnostic(d, doc.result.sources)
        for d in doc.result.diagnostics
        if d.span.file == doc.path
    ]
