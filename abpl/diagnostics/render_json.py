"""Render diagnostics as JSON (stable key order), for tools and CI."""

from __future__ import annotations

import json
from collections.abc import Iterable

from .diagnostic import Diagnostic


def to_json_value(diagnostics: Iterable[Diagnostic]) -> dict:
    items = [d.to_json() for d in diagnostics]
    return {
        "diagnostics": items,
        "errors": sum(1 for d in items if d["severity"] == "error"),
        "warnings": sum(1 for d in items if d["severity"] == "warning"),
    }


def render_json(diagnostics: Iterable[Diagnostic]) -> str:
    return json.dumps(to_json_value(diagnostics), indent=2, sort_keys=True)
