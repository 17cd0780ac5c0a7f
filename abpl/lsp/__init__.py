"""The ABPL language server (`abplc lsp`, `python -m abpl.lsp`).

    server.py      pygls wiring: thin handlers, each wrapped so that no input kills the server
    workspace.py   open documents (texts, versions, incremental edits), snapshots, debouncing
    document.py    a `Document`: one version of one file, compiled with its program
    convert.py     spans ↔ LSP ranges (0-based, UTF-16), compiler diagnostics → LSP diagnostics
    features/      one module per feature, functions of a `Document` (unit-testable without a server)
"""
