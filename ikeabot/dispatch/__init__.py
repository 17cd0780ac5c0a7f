"""The dispatcher (paper Sections VI and VIII): runs a recipe on a heterogeneous team.

    from ikeabot.dispatch import dispatch
    result = dispatch(program)          # program = compile_paths([blueprint, recipe]).program
    result.timeline.render(); result.failure

Modules: order (partial order), bind (completing bindings), allocate (roles,
priorities), durations, execute (the event loop), timeline, report (failures),
command (the `ikeabot dispatch` subcommand).
"""
from .execute import DispatchResult, dispatch, steps_from_plan  # noqa: F401
