"""The ABPL language server (`abplc lsp`, `python -m abpl.lsp`), on pygls 2.

    main.py        command-line options and start-up (`abplc lsp` and `python -m abpl.lsp`)
    transport.py   the input loop: stdin or TCP bytes → frames → messages → the protocol
    framing.py     the base protocol's framing (Content-Length), resynchronising on bad input
    messages.py    a body → a JSON-RPC message, an error to answer, or a reason to drop it
    protocol.py    the lifecycle (-32002 before initialize, …), strict parameter types, UTF-16
    server.py      pygls wiring: thin handlers; a failing handler is an internal error (-32603)
    workspace.py   open documents (texts, versions, incremental edits), snapshots, debouncing
    document.py    a `Document`: one version of one file, compiled with its program (the driver)
    convert.py     spans ↔ LSP ranges (0-based, UTF-16), compiler diagnostics → LSP diagnostics
    features/      one module per feature, functions of a `Document` (unit-testable without a server)
"""
