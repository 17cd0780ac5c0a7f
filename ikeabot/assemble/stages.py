"""The six stages of `ikeabot assemble`, one adapter function each.

    preplan    PARTS.yaml                          -> assembly.json, assembly.png
    blueprint  PARTS.yaml, assembly.json           -> blueprint.abpl
    compile    blueprint.abpl                      -> domain.pddl, problem.pddl
    plan       blueprint.abpl                      -> recipe.abpl, plan.json
    dispatch   blueprint.abpl, recipe.abpl [, TEAM]-> schedule.json, schedule.png
    simulate   the above, PARTS.yaml [, TEAM]      -> sim.json, frames/*.png (--video: run.mp4)

Every stage reads its inputs from files (the user's, or those earlier stages
wrote into OUT), so a run that starts at any stage (`--from`) is the same
code as a run that goes through. Each adapter is the one place that knows
the API of the stage it calls; it returns a `StageOutcome` (what it wrote,
its figures) or raises `StageError` naming the stage, the file and the cause.
"""
from __future__ import annotations

import json
from collections.abc import Callable
from pathlib import Path

from .files import staged_dir, staged_file, write_text
from .inputs import assembly_from_json, compile_program, load_kit, load_team, need, read_json
from .model import PRODUCES, STAGES, Inputs, Say, StageError, StageOutcome

__all__ = ["ADAPTERS", "PRODUCES", "STAGES", "Inputs", "StageError", "StageOutcome"]


# ------------------------------------------------------------------ preplan
def preplan(inp: Inputs, say: Say) -> StageOutcome:
    from ikeabot.preplan.errors import InfeasibleError
    from ikeabot.preplan.output import assembly_data, dumps
    from ikeabot.preplan.render import render_assembly
    from ikeabot.preplan.score import ScoringParams, params_for
    from ikeabot.preplan.build import plan_build
    from ikeabot.preplan.search import plan_assembly

    kit = load_kit(inp.spec, "preplan")
    try:
        result = plan_assembly(kit, params_for(kit, ScoringParams()), say)
        build = plan_build(kit, result.best)
    except InfeasibleError as exc:
        raise StageError("preplan", inp.spec, exc.problems) from None
    data = assembly_data(kit, result, build)
    with staged_file(inp.out / "assembly.png") as tmp:
        render_assembly(kit, build.placed_in_build_frame(result.best), tmp, build.rest_transform)
    write_text(inp.out / "assembly.json", dumps(data))
    notes = () if result.complete else ("the search budget ran out: the assembly is the best found, not proven best",)
    return StageOutcome(("assembly.json", "assembly.png"), {
        "parts": len(data["parts"]), "matings": len(data["matings"]), "score": data["score"],
        "plausible assemblies": result.plausible, "search nodes": result.nodes,
        "reorientation": build.reorientation or "none"}, notes)


# ------------------------------------------------------------------ blueprint
def blueprint(inp: Inputs, say: Say) -> StageOutcome:
    from ikeabot.preplan.blueprint import generate_blueprint
    from ikeabot.preplan.build import plan_build
    from ikeabot.preplan.errors import InfeasibleError

    path = need(inp, "assembly.json", "blueprint")
    kit = load_kit(inp.spec, "blueprint")
    data = read_json(path, "blueprint")
    asm = assembly_from_json(kit, data, path)
    say("resting pose and build of the assembly")
    try:
        build = plan_build(kit, asm)   # assembly.json is in the build frame: the same build again
    except InfeasibleError as exc:
        raise StageError("blueprint", inp.spec, exc.problems) from None
    # one robot of each role, as in the paper: the dispatcher binds the team's robots to the steps
    text = generate_blueprint(kit, asm, build, spec_name=inp.spec.name, score=-asm.cost)
    write_text(inp.out / "blueprint.abpl", text)
    return StageOutcome(("blueprint.abpl",), {"lines": text.count("\n")})


# ------------------------------------------------------------------ compile
def compile_stage(inp: Inputs, say: Say) -> StageOutcome:
    from abpl.backends.pddl import PddlUnsupported, emit_pddl

    path = need(inp, "blueprint.abpl", "compile")
    program, warnings = compile_program([path], "compile")
    metrics = {"types": len(program.types), "objects": len(program.objects) - 1, "actions": len(program.actions),
               "goals": len(program.goals), "state variables": len(program.variables)}
    say("PDDL (adl profile)")
    try:
        domain, problem = emit_pddl(program, "adl")
    except PddlUnsupported as exc:
        return StageOutcome((), metrics, warnings + (f"no PDDL: the adl profile cannot express this program: {exc}",))
    write_text(inp.out / "domain.pddl", domain)
    write_text(inp.out / "problem.pddl", problem)
    return StageOutcome(("domain.pddl", "problem.pddl"), metrics, warnings)


# ------------------------------------------------------------------ plan
def plan(inp: Inputs, say: Say) -> StageOutcome:
    from abpl import driver
    from abpl.backends.recipe import emit_recipe
    from abpl.planner.request import PlanRequest
    from abpl.planner.partial_order import deorder

    path = need(inp, "blueprint.abpl", "plan")
    program, _ = compile_program([path], "plan")
    if not program.goals:
        raise StageError("plan", path, "the blueprint declares no goal, so there is nothing to plan for")
    say("native planner")
    outcome = driver.plan(program, PlanRequest(planner="native"))
    if isinstance(outcome, str):
        raise StageError("plan", path, outcome)
    summary, steps = outcome
    if steps is None:
        raise StageError("plan", path, f"no plan: {summary['message']}")
    order = deorder(program, steps)
    recipe = emit_recipe(program, steps, order, header=f"Recipe for {path.name}: {len(steps)} steps, "
                                                       f"planned by `ikeabot assemble` (native planner).")
    record = {"planner": summary["planner"], "mode": summary.get("mode"), "length": len(steps),
              "time_s": summary["time_s"], "expanded": summary.get("expanded"), "steps": summary["steps"],
              "order": sorted([a + 1, b + 1] for a, b in order.edges)}
    write_text(inp.out / "recipe.abpl", recipe)
    write_text(inp.out / "plan.json", json.dumps(record, indent=2) + "\n")
    width = max((len(g) for g in _generations(order)), default=0)
    return StageOutcome(("recipe.abpl", "plan.json"), {
        "steps": len(steps), "ordering constraints": order.number_of_edges(), "max parallel steps": width,
        "planner time s": summary["time_s"]})


def _generations(order):
    import networkx as nx

    return list(nx.topological_generations(order))


# ------------------------------------------------------------------ dispatch
def dispatch(inp: Inputs, say: Say) -> StageOutcome:
    """The dispatcher's own calls (ikeabot.dispatch.command): the team file, robots it names added to the
    blueprint, the timed executor, OUT/schedule.json and schedule.png (ikeabot.dispatch.schedule)."""
    from ikeabot.dispatch import dispatch as run_dispatch
    from ikeabot.dispatch.command import compile_program as compile_with_team
    from ikeabot.dispatch.schedule import write_schedule
    from ikeabot.dispatch.team import Team

    blue, recipe = need(inp, "blueprint.abpl", "dispatch"), need(inp, "recipe.abpl", "dispatch")
    team = load_team(inp.team, "dispatch") if inp.team is not None else None
    compile_program([blue, recipe], "dispatch")  # compile errors in the stage's own words, with positions
    program, problems = compile_with_team(str(blue), str(recipe), team)
    if program is None:
        raise StageError("dispatch", inp.team or recipe, problems)
    team = team or Team.from_program(program)
    if not team.robots:
        raise StageError("dispatch", blue, "the blueprint has no robot objects and no --team was given")
    say(f"timed executor, {len(team.robots)} robots")
    try:
        result = run_dispatch(program, team=team)
    except ValueError as exc:
        raise StageError("dispatch", recipe, str(exc)) from None
    with staged_dir(inp.out) as scratch:
        write_schedule(result, scratch)
    metrics = {"makespan s": result.makespan, "critical path s": result.critical_path,
               "robots": len(team.robots), "steps run": len(result.timeline.executions)}
    files = ("schedule.json", "schedule.png")
    if result.failure is not None:
        return StageOutcome(files, metrics, failure=result.failure.render(), failure_file=str(recipe))
    return StageOutcome(files, metrics)


# ------------------------------------------------------------------ simulate
def simulate(inp: Inputs, say: Say) -> StageOutcome:
    """The simulator's own calls (ikeabot.sim.command): the kit from PARTS.yaml and assembly.json, the team,
    youBots in MuJoCo driven by the dispatcher, verification from physics; OUT/sim.json, and with a GL
    context the key frames (frames/*.png, always) and, with --video, run.mp4 (ikeabot.sim.render)."""
    from ikeabot.dispatch.command import compile_program as compile_with_team
    from ikeabot.dispatch.team import Team
    from ikeabot.sim.execute import Options, simulate as run_simulation
    from ikeabot.sim.kit import KitError, kit_from_spec, load_assembly
    from ikeabot.sim.mapping import build_mapping

    blue, recipe = need(inp, "blueprint.abpl", "simulate"), need(inp, "recipe.abpl", "simulate")
    assembly = need(inp, "assembly.json", "simulate")
    team = load_team(inp.team, "simulate") if inp.team is not None else None
    compile_program([blue, recipe], "simulate")
    program, problems = compile_with_team(str(blue), str(recipe), team)
    if program is None:
        raise StageError("simulate", inp.team or recipe, problems)
    team = team or Team.from_program(program)
    try:
        kit = load_assembly(assembly, kit_from_spec(inp.spec))
    except KitError as exc:
        raise StageError("simulate", assembly, exc.problems) from None
    try:
        build_mapping(program, kit)
    except KitError as exc:
        raise StageError("simulate", blue, exc.problems) from None
    with staged_dir(inp.out) as scratch:
        frames = scratch / "frames"
        say(f"MuJoCo, {len(team.robots)} youBots" + (", recording" if inp.video else ""))
        report = run_simulation(program, kit, team, Options(frames_dir=str(frames),
                                                            video_dir=str(frames) if inp.video else None))
        data = report.to_json()
        files, notes = ["sim.json"], []
        if (frames / "run.mp4").is_file():
            (frames / "run.mp4").replace(scratch / "run.mp4")
            files.append("run.mp4")
        if frames.is_dir() and any(frames.iterdir()):
            files.append("frames")
        render = data.get("render") or {}
        if inp.video and "run.mp4" not in files:
            notes.append(f"no video: {render.get('message') or 'the simulator rendered nothing'}")
        if isinstance(render, dict):  # the files' places in OUT, not in the scratch directory
            render["video"] = "run.mp4" if "run.mp4" in files else None
            render["key_frames"] = [f"frames/{Path(k).name}" for k in render.get("key_frames") or []]
        write_text(scratch / "sim.json", json.dumps(data, indent=2) + "\n")
    parts = data.get("parts") or {}
    metrics = {"steps simulated": len(data.get("steps") or []),
               "steps failed": sum(1 for st in data.get("steps") or [] if not st.get("ok")),
               "goal met": data.get("goal_met"), "simulated s": data.get("sim_time_s"),
               "wall s": data.get("wall_time_s"), "teleports": data.get("teleports"),
               "collisions": data.get("collisions"),
               "checks passed": sum(1 for c in data.get("checks") or [] if c.get("ok")),
               "checks": len(data.get("checks") or [])}
    if parts:
        worst_m = max(float(v.get("pos_error_m") or 0.0) for v in parts.values())
        worst_deg = max(float(v.get("angle_error_deg") or 0.0) for v in parts.values())
        metrics["pose error"] = f"worst {worst_m * 1000:.1f} mm / {worst_deg:.2f}° over {len(parts)} parts"
    failure = None
    if not report.success:
        failure = "the furniture is not assembled:\n" + "\n".join(report.causes or ["the run failed"])
    return StageOutcome(tuple(files), metrics, tuple(notes), failure, str(inp.out / "sim.json") if failure else None)


ADAPTERS: dict[str, Callable[[Inputs, Say], StageOutcome]] = {
    "preplan": preplan, "blueprint": blueprint, "compile": compile_stage, "plan": plan,
    "dispatch": dispatch, "simulate": simulate,
}
