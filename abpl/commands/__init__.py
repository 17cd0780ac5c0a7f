"""The subcommands of `abplc`: one module each, with `register(subparsers)` and `run(args) -> int`."""
