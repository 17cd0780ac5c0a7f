"""Diagnostics: codes, spans, the Diagnostic value, and renderers (text, JSON).

The LSP renderer lives in abpl.lsp; checks never format text themselves.
"""

from .codes import Code, Severity
from .diagnostic import Diagnostic, DiagnosticSink, Label, error
from .span import SourceFile, Span

__all__ = ["Code", "Severity", "Diagnostic", "DiagnosticSink", "Label", "error", "SourceFile", "Span"]
