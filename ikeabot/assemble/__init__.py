"""`ikeabot assemble`: the whole pipeline in one command, and its report."""
