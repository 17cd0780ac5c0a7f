"""The MuJoCo backend: KUKA youBots assemble a kit in one physics world, and physics is verified.

    from ikeabot.sim.execute import Options, simulate
    from ikeabot.sim.kit import kit_from_spec, load_assembly
    kit = load_assembly("assembly.json", kit_from_spec("parts.yaml"))
    report = simulate(program, kit)          # report.success, report.to_json() (sim.json)

Modules (docs/sim.md): kit (shapes, masses, holes, target assembly), mapping (blueprint names
from the preplanner), scene (the MjSpec), crew (robots in the scene), world (the running model,
the one door for state writes), guard (zero teleports), tasks (a step's effects -> a task),
actions (a task -> the robots' action state machine), executor (the dispatcher's physics
executor), verify (the state read back from physics, goals and checks), render (video),
execute (one run, sim.json), command (`ikeabot simulate`), noise (trial noise). The robot model
is ikeabot.sim.robot, its controllers ikeabot.sim.skills.
"""
