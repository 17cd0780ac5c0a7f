"""Signature help for the arguments of an action in a recipe step."""

from __future__ import annotations

from lsprotocol import types as lsp

from ..document import Document
from .completion import actions, param_label
from .context import context_at, open_call


def signature_help(doc: Document, offset: int) -> lsp.SignatureHelp | None:
    ctx = context_at(doc, offset)
    st = ctx.statement
    if not st or st[0].type != "STEP" or any(t.type in ("WITH", "AFTER") for t in st):
        return None
    call = open_call(st)
    if call is None or call[0] < 0:
        return None
    before, arg = call
    name = str(st[before])
    sig = next((a for a in actions(doc) if a.name == name), None)
    if sig is None:
        return None
    params = []
    pos = len(sig.name) + 1
    for p in sig.params:
        text = param_label(p)
        params.append(lsp.ParameterInformation(label=(pos, pos + len(text)),
                                               documentation=f"an object of type `{p[1]}`" if p[2] is None
                                               else f"a group of {p[2]} objects of type `{p[1]}`"))
        pos += len(text) + 2
    info = lsp.SignatureInformation(label=sig.label, documentation=sig.doc, parameters=params,
                                    active_parameter=min(arg, max(len(params) - 1, 0)))
    return lsp.SignatureHelp(signatures=[info], active_signature=0, active_parameter=info.active_parameter)
