"""The module ikeabot.cli loads for the `dispatch` subcommand (see ikeabot/dispatch/command.py)."""
from .command import register, run  # noqa: F401
