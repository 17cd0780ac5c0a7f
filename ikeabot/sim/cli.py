"""The module ikeabot.cli loads for the `simulate` subcommand (see ikeabot/sim/command.py)."""
from .command import register, run  # noqa: F401
