"""The server's side of JSON-RPC and of the LSP lifecycle, on top of pygls.

`AbplProtocol.receive` takes a checked envelope (`messages.Message`) and:

- answers every request that cannot be handled, so that none stays unanswered:
  before `initialize`, -32002 (ServerNotInitialized); a second `initialize` or any
  request after `shutdown`, -32600 (InvalidRequest); parameters that do not have the
  protocol's types, -32602 (InvalidParams) naming the field and what is wrong;
- drops notifications before `initialize` and after `shutdown` (except `exit`), and
  malformed ones, with a line in the log;
- hands everything else to pygls, which runs the handler and answers it.

Parameters are checked by `strict_converter`: lsprotocol's types with JSON's own
types kept apart (pygls would read `"5"` or `true` as the line 5 or 1, or `5` as a URI).

The server speaks UTF-16 positions only (every client must support them; pygls 2 would
otherwise take the client's first preference, e.g. Neovim's UTF-8, that `convert` does not count in).
"""

from __future__ import annotations

import logging
import re
from typing import Any

import attrs
from cattrs import Converter
from cattrs.v import format_exception, transform_error
from lsprotocol import types as lsp
from pygls.protocol import JsonRPCNotification, JsonRPCRequestMessage, JsonRPCResponseMessage, LanguageServerProtocol
from pygls.protocol import default_converter, lsp_method

from .messages import Dropped, Message, Reply

log = logging.getLogger("abpl.lsp")

_JSON_TYPES = {int: "an integer", str: "a string", bool: "a boolean", float: "a number"}


def _strict(kind: type):
    def structure(value: Any, _: type) -> Any:
        if isinstance(value, bool) and kind is not bool:
            raise TypeError(f"expected {_JSON_TYPES[kind]}, got a boolean")
        if kind is float and isinstance(value, int):
            return float(value)
        if not isinstance(value, kind):
            raise TypeError(f"expected {_JSON_TYPES[kind]}, got {_json_name(value)}")
        return value

    return structure


def _json_name(value: Any) -> str:
    if value is None:
        return "null"
    if isinstance(value, (int, float)):
        return f"the number {value!r}"
    if isinstance(value, str):
        return "a string"
    return "an array" if isinstance(value, list) else "an object"


def strict_converter() -> Converter:
    converter = default_converter()
    for kind in (int, str, bool, float):
        converter.register_structure_hook(kind, _strict(kind))
    return converter


_SNAKE = re.compile(r"_([a-z0-9])")
_LAST = re.compile(r"(\.[A-Za-z0-9_]+|\[[^\]]*\])$")
# What Python says when a generated structure function indexes a value that is not an object:
# the value at fault is the parent of the field being read.
_NOT_AN_OBJECT = ("indices must be integers", "is not subscriptable", "is not iterable", "has no attribute 'get'")


def _describe(exc: BaseException, _type: Any) -> str:
    if isinstance(exc, KeyError):
        return "missing"
    if isinstance(exc, TypeError) and any(s in str(exc) for s in _NOT_AN_OBJECT):
        return "expected an object"
    if isinstance(exc, (TypeError, ValueError)) and str(exc):
        return str(exc)
    return format_exception(exc, _type)


def describe(exc: BaseException) -> str:
    """What is wrong with a message's fields, with their JSON names (`params.textDocument.uri: …`)."""
    problems: list[str] = []
    for line in transform_error(exc, path="$", format_exception=_describe):
        text, _, path = line.rpartition(" @ ")
        if text == "expected an object":
            path = _LAST.sub("", path)
        path = _SNAKE.sub(lambda m: m.group(1).upper(), path.removeprefix("$").lstrip("."))
        problem = f"{path}: {text}" if path else text
        if problem not in problems:
            problems.append(problem)
    return "; ".join(problems) or str(exc)


class AbplProtocol(LanguageServerProtocol):
    def __init__(self, server, converter: Converter) -> None:
        super().__init__(server, converter)
        self.initialize_received = False

    # ---------------------------------------------------------------- receiving
    def receive(self, message: Message) -> None:
        if message.kind == "request":
            refusal = self._refusal(message.method)
            if refusal is not None:
                self.send_error(Reply(message.id, *refusal))
                return
        elif message.kind == "notification" and message.method != lsp.EXIT:
            if not self.initialize_received or self._shutdown:
                when = "before `initialize`" if not self.initialize_received else "after `shutdown`"
                log.warning("dropped notification %s %s", message.method, when)
                return
        try:
            structured = self.structure_message(message.data)
        except Exception as exc:  # noqa: BLE001 — any failure to read the message is the client's
            problem = f"invalid params for {message.method}: {describe(exc)}" if message.method else f"invalid response: {describe(exc)}"
            if message.kind == "request":
                self.send_error(Reply(message.id, lsp.ErrorCodes.InvalidParams, problem))
            else:
                log.warning("dropped %s: %s", message.kind, problem)
            return
        if message.kind == "request" and message.method == lsp.INITIALIZE:
            self.initialize_received = True
        self.handle_message(structured)

    def _refusal(self, method: str) -> tuple[int, str] | None:
        """(code, message) of the error that answers a request the lifecycle does not allow now."""
        if self._shutdown:
            return lsp.ErrorCodes.InvalidRequest, f"the server is shutting down: `{method}` after `shutdown`"
        if method == lsp.INITIALIZE and self.initialize_received:
            return lsp.ErrorCodes.InvalidRequest, "`initialize` may be sent only once"
        if method != lsp.INITIALIZE and not self.initialize_received:
            return lsp.ErrorCodes.ServerNotInitialized, f"the server is not initialized: `{method}` before `initialize`"
        return None

    def structure_message(self, data: dict[str, Any]):
        """The message as lsprotocol's type for its method (pygls' generic types for others).

        Raises on a mismatch (pygls' own version logs a traceback for every bad message)."""
        method = data.get("method")
        if "id" in data and "error" in data:
            kind = lsp.ResponseErrorMessage
        elif "id" in data and method is not None:
            kind = self.get_message_type(method) or JsonRPCRequestMessage
        elif "id" in data:
            kind = self._result_types.pop(data["id"], None) or JsonRPCResponseMessage
        else:
            kind = self.get_message_type(method) or JsonRPCNotification
        return self._converter.structure(data, kind)

    # ------------------------------------------------------------------ sending
    def send_error(self, reply: Reply) -> None:
        """An error response (with `"id": null` when the id is unknown: lsprotocol's types would omit it)."""
        self._send_data({"jsonrpc": "2.0", "id": reply.id, "error": {"code": int(reply.code), "message": reply.message}})

    def drop(self, dropped: Dropped) -> None:
        log.warning("dropped message: %s", dropped.reason)

    # ---------------------------------------------------------------- lifecycle
    @lsp_method(lsp.INITIALIZE)
    def lsp_initialize(self, params: lsp.InitializeParams):
        return (yield from super().lsp_initialize(_utf16_only(params)))


def _utf16_only(params: lsp.InitializeParams) -> lsp.InitializeParams:
    general = params.capabilities.general
    if general is None or general.position_encodings is None:
        return params
    general = attrs.evolve(general, position_encodings=[lsp.PositionEncodingKind.Utf16])
    return attrs.evolve(params, capabilities=attrs.evolve(params.capabilities, general=general))
