"""A raw peer for the language server: framed bytes on its stdin, framed messages read
back from its stdout, with nothing in between (no client library to tidy the input).

    with Wire.start() as wire:
        wire.send_body(b"[]")                      # anything, framed
        wire.send({"jsonrpc": "2.0", ...})         # a JSON object, framed
        replies = wire.until_response(7)           # every message up to the response to id 7

The server handles messages one after another and answers a malformed one at once,
so `until_response(id)` of a request sent last returns exactly what the input before
it caused. Reads wait on the pipe (select) with a timeout that only bounds a failure.
"""

from __future__ import annotations

import json
import os
import select
import subprocess
import tempfile
from pathlib import Path

from clis import ABPLC

SERVER = [*ABPLC, "lsp"]
TIMEOUT = 30.0


class Wire:
    def __init__(self, proc: subprocess.Popen, stderr) -> None:
        self.proc = proc
        self.stderr = stderr
        self.buffer = b""
        self.next_id = 1000

    @classmethod
    def start(cls) -> Wire:
        stderr = tempfile.TemporaryFile()
        proc = subprocess.Popen(SERVER, stdin=subprocess.PIPE, stdout=subprocess.PIPE, stderr=stderr)
        return cls(proc, stderr)

    def __enter__(self) -> Wire:
        return self

    def __exit__(self, *exc) -> None:
        self.close()

    def close(self) -> None:
        if self.proc.poll() is None:
            self.proc.kill()
            self.proc.wait()
        for stream in (self.proc.stdin, self.proc.stdout):
            try:
                stream.close()
            except OSError:
                pass
        self.stderr.close()

    # ---------------------------------------------------------------- sending
    def send_raw(self, data: bytes) -> None:
        self.proc.stdin.write(data)
        self.proc.stdin.flush()

    def send_body(self, body: bytes) -> None:
        self.send_raw(b"Content-Length: %d\r\n\r\n" % len(body) + body)

    def send(self, message: dict) -> None:
        self.send_body(json.dumps(message).encode("utf-8"))

    def request(self, method: str, params=None, ident=None) -> int | str:
        if ident is None:
            self.next_id += 1
            ident = self.next_id
        message = {"jsonrpc": "2.0", "id": ident, "method": method}
        if params is not None:
            message["params"] = params
        self.send(message)
        return ident

    def notify(self, method: str, params=None) -> None:
        message = {"jsonrpc": "2.0", "method": method}
        if params is not None:
            message["params"] = params
        self.send(message)

    def initialize(self, root: Path | None = None) -> dict:
        ident = self.request("initialize", {"processId": None, "rootUri": root.as_uri() if root else None,
                                            "capabilities": {}})
        (reply,) = [m for m in self.until_response(ident) if m.get("id") == ident]
        self.notify("initialized", {})
        return reply

    # ---------------------------------------------------------------- reading
    def read_message(self) -> dict:
        while True:
            head, sep, rest = self.buffer.partition(b"\r\n\r\n")
            if sep:
                length = None
                for line in head.split(b"\r\n"):
                    name, _, value = line.partition(b":")
                    if name.strip().lower() == b"content-length":
                        length = int(value)
                assert length is not None, f"a message from the server without Content-Length: {head!r}"
                if len(rest) >= length:
                    self.buffer = rest[length:]
                    return json.loads(rest[:length])
            self._fill()

    def _fill(self) -> None:
        fd = self.proc.stdout.fileno()
        ready, _, _ = select.select([fd], [], [], TIMEOUT)
        assert ready, f"no answer from the server in {TIMEOUT} s\n{self.log()}"
        data = os.read(fd, 65536)
        assert data, f"the server closed its output (exit code {self.proc.poll()})\n{self.log()}"
        self.buffer += data

    def until_response(self, ident) -> list[dict]:
        """Every message up to and including the response to request `ident`."""
        out = []
        while True:
            message = self.read_message()
            out.append(message)
            if message.get("id") == ident and "method" not in message:
                return out

    def errors_before(self, ident) -> list[dict]:
        """The error responses that came before the response to `ident` (which must be a success)."""
        messages = self.until_response(ident)
        *before, last = messages
        assert "error" not in last, last
        return [m for m in before if "error" in m]

    def ping(self) -> int:
        """A request every live server answers (a hover on a document nobody opened: null)."""
        return self.request("textDocument/hover", {"textDocument": {"uri": "file:///nowhere/never-opened.abpl"},
                                                   "position": {"line": 0, "character": 0}})

    def wait(self) -> int:
        return self.proc.wait(timeout=TIMEOUT)

    def log(self) -> str:
        self.stderr.seek(0)
        return self.stderr.read().decode("utf-8", "replace")
