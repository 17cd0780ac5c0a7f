"""Files that are not regular files (a named pipe, a socket) are refused with a clear error
before anything is read — opening or reading a FIFO without a writer would block the front
end — and the language server's formatter keeps a UTF-8 byte-order mark as `abplc fmt` does."""

from __future__ import annotations

import os
import socket

import pytest

from abpl.lsp.document import analyse
from abpl.lsp.features.formatting import format_document, formatted
from abpl.lsp.convert import uri_of
from clis import ABPLC, run

pytestmark = pytest.mark.skipif(not hasattr(os, "mkfifo"), reason="named pipes need a POSIX system")


@pytest.fixture
def fifo(tmp_path):
    path = tmp_path / "pipe.abpl"
    os.mkfifo(path)
    return path


def test_an_import_of_a_fifo_is_refused_at_the_import(tmp_path, fifo):
    main = tmp_path / "main.abpl"
    main.write_text('import "pipe.abpl";\ntype A {}\n')
    p = run(ABPLC, "check", str(main), timeout=60)  # a blocking open would time out here
    assert p.returncode == 1, p.stderr
    assert f"{main}:1:1: error[E0601]: cannot import `pipe.abpl`: it is a named pipe (FIFO), not a regular file" \
        in p.stderr
    assert "Traceback" not in p.stderr


@pytest.mark.parametrize("command", [["check"], ["fmt", "--check"], ["plan"]])
def test_a_fifo_named_on_the_command_line_is_refused(fifo, command):
    p = run(ABPLC, *command, str(fifo), timeout=60)
    assert p.returncode == 1, p.stderr
    assert f"cannot read `{fifo}`: it is a named pipe (FIFO), not a regular file" in p.stderr
    assert "Traceback" not in p.stderr


@pytest.mark.parametrize("name", ["-", "/dev/stdin"])
def test_standard_input_is_read_even_when_it_is_a_pipe(name):
    p = run(ABPLC, "check", name, input="type A {}\nobject a(A) {}\n", timeout=60)  # input= is a pipe
    assert p.returncode == 0 and "1 object" in p.stderr, p.stderr
    bad = run(ABPLC, "check", name, input="type A {\n", timeout=60)
    assert bad.returncode == 1 and f"{name}:2:1: error[E0003]" in bad.stderr, bad.stderr


def test_a_socket_is_refused(tmp_path):
    path = tmp_path / "s.abpl"
    server = socket.socket(socket.AF_UNIX)
    try:
        server.bind(str(path))
        p = run(ABPLC, "check", str(path), timeout=60)
    finally:
        server.close()
    assert p.returncode == 1 and "it is a socket, not a regular file" in p.stderr, p.stderr


def test_a_character_device_is_still_read_up_to_the_size_limit():
    p = run(ABPLC, "check", "/dev/null", timeout=60)  # empty: a valid (empty) program
    assert p.returncode == 0, p.stderr


BOM = "\ufeff"


def test_the_lsp_formatter_keeps_a_byte_order_mark(tmp_path):
    text = BOM + "type   A {}\n"
    assert formatted(text, "x.abpl") == BOM + "type A {}\n"
    assert formatted("type   A {}\n", "x.abpl") == "type A {}\n"
    path = str(tmp_path / "bp.abpl")
    (edit,) = format_document(analyse(uri_of(path), path, 1, text))
    assert edit.new_text == BOM + "type A {}\n"


def test_a_formatted_document_with_a_byte_order_mark_needs_no_edit(tmp_path):
    path = str(tmp_path / "bp.abpl")
    assert format_document(analyse(uri_of(path), path, 1, BOM + "type A {}\n")) == []
