"""`abplc lsp` (the command line's subcommand) is the same server as `python -m abpl.lsp`."""

from __future__ import annotations

import subprocess

import pytest
import pytest_lsp
from lsprotocol import types as lsp
from pytest_lsp import ClientServerConfig, LanguageClient

from clis import ABPLC, PYTHON, run


@pytest_lsp.fixture(config=ClientServerConfig(server_command=[*ABPLC, "lsp"]))
async def abplc(lsp_client: LanguageClient):
    client = lsp.ClientCapabilities(text_document=lsp.TextDocumentClientCapabilities(
        rename=lsp.RenameClientCapabilities(prepare_support=True)))
    result = await lsp_client.initialize_session(lsp.InitializeParams(capabilities=client))
    assert result.server_info.name == "abpl-lsp"
    caps = result.capabilities
    assert caps.text_document_sync.change == lsp.TextDocumentSyncKind.Incremental
    # prepareRename is announced to a client that supports it (the spec: RenameOptions only then)
    assert caps.rename_provider.prepare_provider and caps.hover_provider and caps.semantic_tokens_provider
    assert caps.position_encoding == lsp.PositionEncodingKind.Utf16
    yield
    await lsp_client.shutdown_session()


@pytest.mark.asyncio
async def test_abplc_lsp_publishes_diagnostics(abplc, tmp_path):
    uri = (tmp_path / "a.abpl").as_uri()
    waiting = abplc.wait_for_notification(lsp.TEXT_DOCUMENT_PUBLISH_DIAGNOSTICS)
    abplc.text_document_did_open(lsp.DidOpenTextDocumentParams(
        text_document=lsp.TextDocumentItem(uri=uri, language_id="abpl", version=1, text="type A { property(bool) x; }\n")))
    params = await waiting
    assert params.uri == uri and params.version == 1
    assert [d.code for d in params.diagnostics] == ["E0202"]


def test_bad_options_are_a_usage_error(tmp_path):
    for args, words in [(["--tcp", "x"], "not a port number"), (["--tcp", "70000"], "between 1 and 65535")]:
        done = run(ABPLC, "lsp", *args, stdin=subprocess.DEVNULL)
        assert done.returncode == 2 and words in done.stderr and "Traceback" not in done.stderr
    done = run(ABPLC, "lsp", "--log-file", tmp_path, stdin=subprocess.DEVNULL)
    assert done.returncode == 1 and f"cannot write the log file {tmp_path}" in done.stderr and "Traceback" not in done.stderr



def test_python_m_abpl_lsp_is_the_same_server():
    done = run((PYTHON, "-m", "abpl.lsp"), "--help")
    assert done.returncode == 0 and "--tcp PORT" in done.stdout and "--log-file" in done.stdout


def test_tcp_serves_one_client_then_exits():
    import json
    import select
    import socket

    with socket.socket() as probe:  # a free port
        probe.bind(("127.0.0.1", 0))
        port = probe.getsockname()[1]
    server = subprocess.Popen([*ABPLC, "lsp", "--tcp", str(port)], stdin=subprocess.DEVNULL, stderr=subprocess.PIPE)
    try:
        ready, _, _ = select.select([server.stderr], [], [], 60)
        assert ready and server.stderr.readline().decode().strip() == f"abplc lsp: listening on 127.0.0.1:{port}"
        with socket.create_connection(("127.0.0.1", port), timeout=60) as conn:
            stream = conn.makefile("rwb")

            def send(message):
                body = json.dumps(message).encode()
                stream.write(b"Content-Length: %d\r\n\r\n" % len(body) + body)
                stream.flush()

            def receive():
                length = int(stream.readline().split(b":")[1])
                while stream.readline().strip():
                    pass
                return json.loads(stream.read(length))

            send({"jsonrpc": "2.0", "id": 1, "method": "shutdown"})
            assert receive()["error"]["code"] == -32002
            send({"jsonrpc": "2.0", "id": 2, "method": "initialize", "params": {"capabilities": {}}})
            assert receive()["result"]["serverInfo"]["name"] == "abpl-lsp"
            send({"jsonrpc": "2.0", "id": 3, "method": "shutdown"})
            assert receive() == {"jsonrpc": "2.0", "id": 3, "result": None}
            send({"jsonrpc": "2.0", "method": "exit"})
            assert server.wait(timeout=60) == 0
        assert "Traceback" not in server.stderr.read().decode()
    finally:
        if server.poll() is None:
            server.kill()
        server.wait()
        server.stderr.close()


def test_the_server_does_not_import_the_command_layer():
    # the language server calls the driver; only `abplc lsp` (the command) imports the server
    done = run((PYTHON, "-X", "importtime", "-m", "abpl.lsp", "--help"))
    imported = [line.rsplit("|", 1)[-1].strip() for line in done.stderr.splitlines() if line.startswith("import time:")]
    assert done.returncode == 0 and "abpl.lsp.main" in imported
    assert not [m for m in imported if m.startswith(("abpl.commands", "abpl.cli"))]
