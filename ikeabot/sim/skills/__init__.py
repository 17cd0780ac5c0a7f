"""See ikeabot/sim/__init__.py."""
