"""`python -m abpl.lsp`: the language server over stdio (the same as `abplc lsp`)."""

import sys

from .main import main

sys.exit(main(sys.argv[1:]))
