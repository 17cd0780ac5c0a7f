"""Repeated noisy assemblies (the paper's Section IX trials): `ikeabot trials`.

Modules: run (one trial, its counts, the summary), pool (trials in parallel on
local processes or on Ray), command (the subcommand).
"""
