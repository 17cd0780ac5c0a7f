"""The MuJoCo backend: executes a dispatched recipe in physics and checks the assembly.

    from ikeabot.sim.execute import simulate
    from ikeabot.sim.kit import lack_kit, load_assembly
    result = simulate(program, lack_kit())      # result.ok, result.checks

Modules: kit (shapes, holes, target assembly), scene (MJCF), world (the
running model and the kinematic operations), execute (replaying the steps,
the checks), command (the `ikeabot simulate` subcommand).
"""
