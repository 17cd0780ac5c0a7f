"""One message body → what to do with it (pure, no I/O): a JSON-RPC message to dispatch,
an error response to send back, or a reason to drop it (for the log).

JSON-RPC 2.0 answers what cannot be a message: a body that is not JSON is a parse
error (-32700), anything else that is not a request object an invalid request (-32600),
both with id null unless the object carries a usable id. The Language Server
Protocol sends one message per frame and has no batches: an array is answered with
one invalid-request error per request in it (with that request's id, so that no
request stays unanswered), and an empty array with one error of id null.
Notifications are never answered; a malformed one is dropped.
"""

from __future__ import annotations

import json
from dataclasses import dataclass
from typing import Any, Literal

from lsprotocol.types import ErrorCodes

Id = int | str


@dataclass(frozen=True)
class Message:
    kind: Literal["request", "notification", "response"]
    data: dict[str, Any]  # the decoded JSON object, as the client sent it

    @property
    def method(self) -> str:
        return self.data.get("method", "")

    @property
    def id(self) -> Id | None:
        return self.data.get("id")


@dataclass(frozen=True)
class Reply:
    """An error response to send."""

    id: Id | None
    code: int
    message: str


@dataclass(frozen=True)
class Dropped:
    reason: str


Decoded = Message | Reply | Dropped


def valid_id(value: object) -> bool:
    return isinstance(value, (int, str)) and not isinstance(value, bool)


def decode(body: bytes) -> list[Decoded]:
    try:
        text = body.decode("utf-8")
    except UnicodeDecodeError as exc:
        return [Reply(None, ErrorCodes.ParseError, f"the message is not UTF-8: byte 0x{body[exc.start]:02x} at offset {exc.start}")]
    try:
        value = json.loads(text)
    except RecursionError:
        return [Reply(None, ErrorCodes.ParseError, "the message is not JSON: nested too deeply")]
    except ValueError as exc:  # JSONDecodeError, or an integer with too many digits
        return [Reply(None, ErrorCodes.ParseError, f"the message is not JSON: {exc}")]
    if isinstance(value, list):
        return _batch(value)
    return [envelope(value)]


def _batch(items: list) -> list[Decoded]:
    if not items:
        return [Reply(None, ErrorCodes.InvalidRequest, "an empty array is not a message")]
    out: list[Decoded] = []
    for item in items:
        if not isinstance(item, dict):
            out.append(Reply(None, ErrorCodes.InvalidRequest, "a message must be a JSON object"))
        elif "method" in item and valid_id(item.get("id")):
            out.append(Reply(item["id"], ErrorCodes.InvalidRequest,
                             "batches are not supported: the Language Server Protocol sends one message per frame"))
        else:
            out.append(Dropped("a notification or response inside a batch"))
    return out


def envelope(value: object) -> Decoded:
    """Check the JSON-RPC envelope of one decoded message (its params are checked later, by type)."""
    if not isinstance(value, dict):
        return Reply(None, ErrorCodes.InvalidRequest, f"a message must be a JSON object, not {_json_type(value)}")
    has_id = "id" in value
    ident = value.get("id")
    answer = ident if valid_id(ident) else None
    if "method" in value:
        request = has_id
        problem = None
        if has_id and answer is None:
            problem = f"the id must be an integer or a string, not {_json_type(ident)}"
        elif value.get("jsonrpc") != "2.0":
            problem = 'a message must have "jsonrpc": "2.0"'
        elif not isinstance(value["method"], str):
            problem = f"the method must be a string, not {_json_type(value['method'])}"
        elif "params" in value and not isinstance(value["params"], (dict, list)) and value["params"] is not None:
            return (Reply(answer, ErrorCodes.InvalidParams, f"params must be an object or an array, not {_json_type(value['params'])}")
                    if request else Dropped("params that are not an object or an array"))
        if problem is not None:
            return Reply(answer, ErrorCodes.InvalidRequest, problem) if request else Dropped(problem)
        return Message("request" if request else "notification", value)
    if has_id and ("result" in value or "error" in value):
        if value.get("jsonrpc") != "2.0":
            return Dropped('a response without "jsonrpc": "2.0"')
        return Message("response", value)
    return Reply(answer, ErrorCodes.InvalidRequest, "a message must have a method (request, notification) or a result or an error (response)")


def _json_type(value: object) -> str:
    if value is None:
        return "null"
    if isinstance(value, bool):
        return "a boolean"
    if isinstance(value, (int, float)):
        return "a number"
    if isinstance(value, str):
        return "a string"
    if isinstance(value, list):
        return "an array"
    return "an object"
