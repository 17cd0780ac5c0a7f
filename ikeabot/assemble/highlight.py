"""ABPL source as HTML with syntax colouring, from the compiler's own tokens.

The colours come from the language server's semantic tokens
(abpl.lsp.features.semantic_tokens): keywords and literals from the lexer,
names classified by the symbol index (types, properties, objects, actions,
parameters, goals, steps), comments. So the report colours a blueprint
exactly as an editor running `abplc lsp` does.
"""
from __future__ import annotations

import html
from pathlib import Path


def token_spans(paths, target) -> list[tuple[int, int, int, str, tuple[str, ...]]]:
    """(line 0-based, start, end, token type, modifiers) of `target`, columns in code points;
    `paths` are the files compiled together (a recipe needs its blueprint first)."""
    from abpl.driver import compile_paths
    from abpl.lsp.document import Document
    from abpl.lsp.features.semantic_tokens import TOKEN_MODIFIERS, TOKEN_TYPES, semantic_tokens

    target = str(target)
    text = Path(target).read_text(encoding="utf-8")
    result = compile_paths([str(p) for p in paths])
    data = semantic_tokens(Document(uri=Path(target).resolve().as_uri(), path=target, version=0, text=text,
                                    result=result))
    lines = text.split("\n")
    out = []
    line = col = 0
    for k in range(0, len(data), 5):
        dl, dc, length, kind, mods = data[k:k + 5]
        line, col = line + dl, (col + dc if dl == 0 else dc)
        src = lines[line] if line < len(lines) else ""
        start = _from_utf16(src, col)
        end = _from_utf16(src, col + length)
        names = tuple(m for i, m in enumerate(TOKEN_MODIFIERS) if mods & (1 << i))
        out.append((line, start, end, TOKEN_TYPES[kind], names))
    return out


def _from_utf16(line: str, units: int) -> int:
    """The code-point index of a UTF-16 column in `line`."""
    count = 0
    for i, ch in enumerate(line):
        if count >= units:
            return i
        count += 2 if ord(ch) > 0xFFFF else 1
    return len(line)


def highlight_html(paths, target) -> str:
    """`<span class="tok-keyword">type</span> …` for the whole file, lines joined by newlines
    (for a <pre>); every other character escaped."""
    text = Path(target).read_text(encoding="utf-8")
    spans: dict[int, list] = {}
    for line, start, end, kind, mods in token_spans(paths, target):
        spans.setdefault(line, []).append((start, end, kind, mods))
    out = []
    for n, src in enumerate(text.split("\n")):
        pos, parts = 0, []
        for start, end, kind, mods in sorted(spans.get(n, ())):
            if start < pos:
                continue
            parts.append(html.escape(src[pos:start]))
            classes = " ".join([f"tok-{kind}"] + [f"mod-{m}" for m in mods])
            parts.append(f'<span class="{classes}">{html.escape(src[start:end])}</span>')
            pos = end
        parts.append(html.escape(src[pos:]))
        out.append("".join(parts))
    return "\n".join(out)
