"""The editor files agree with the language: every keyword of the grammar is highlighted,
the grammar's regular expressions compile, and the extension's manifest points at real files."""

from __future__ import annotations

import json
import re
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
VSCODE = ROOT / "editors" / "vscode"


def grammar_keywords() -> set[str]:
    text = (ROOT / "grammars" / "abpl.lark").read_text()
    quoted = set(re.findall(r'"([a-z]+)"', text))
    named = set(re.findall(r'^(?:PRE|POST|TRUE|FALSE|NONE): "([A-Za-z]+)"', text, re.MULTILINE))
    return quoted | named


def tm_patterns(node, out: list[str]) -> list[str]:
    if isinstance(node, dict):
        for key in ("match", "begin", "end"):
            if key in node:
                out.append(node[key])
        for value in node.values():
            tm_patterns(value, out)
    elif isinstance(node, list):
        for value in node:
            tm_patterns(value, out)
    return out


def test_textmate_grammar_covers_every_keyword():
    grammar = json.loads((VSCODE / "syntaxes" / "abpl.tmLanguage.json").read_text())
    patterns = tm_patterns(grammar, [])
    for p in patterns:
        re.compile(p)
    keywords = grammar_keywords()
    assert {"type", "action", "step", "import", "pre", "True", "None"} <= keywords
    missing = {k for k in keywords if not any(re.search(p, k) and re.fullmatch(r".*\\b.*", p) for p in patterns)}
    assert not missing, missing


def test_vim_syntax_covers_every_keyword():
    text = (ROOT / "editors" / "nvim" / "syntax" / "abpl.vim").read_text()
    words = set()
    for line in text.splitlines():
        if line.startswith("syntax keyword"):
            words |= set(line.split()[3:])
    assert grammar_keywords() <= words


def test_extension_manifest_points_at_its_files():
    manifest = json.loads((VSCODE / "package.json").read_text())
    assert (VSCODE / manifest["main"]).is_file()
    (language,) = manifest["contributes"]["languages"]
    assert language["extensions"] == [".abpl"]
    assert json.loads((VSCODE / language["configuration"]).read_text())["comments"]["lineComment"] == "//"
    (grammar,) = manifest["contributes"]["grammars"]
    assert (VSCODE / grammar["path"]).is_file() and grammar["scopeName"] == "source.abpl"
    assert "vscode-languageclient" in manifest["dependencies"]
    assert '"lsp"' in (VSCODE / "extension.js").read_text()
