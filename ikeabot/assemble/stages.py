"""The six stages of `ikeabot assemble`, one adapter function each.

    preplan    PARTS.yaml                          -> assembly.json, assembly.png
    blueprint  PARTS.yaml, assembly.json           -> blueprint.abpl
    compile    blueprint.abpl                      -> domain.pddl, problem.pddl
    plan       blueprint.abpl                      -> recipe.abpl, plan.json
    dispatch   blueprint.abpl, recipe.abpl [, TEAM]-> schedule.json, schedule.png
    simulate   the above, PARTS.yaml               -> sim.json, frames/*.png (+ run.mp4)

Every stage reads its inputs from files (the user's, or those earlier stages
wrote into OUT), so a run that starts at any stage (`--from`) is the same
code as a run that goes through. Each adapter is the one place that knows
the API of the stage it calls; it returns a `StageOutcome` (what it wrote,
its figures) or raises `StageError` naming the stage, the file and the cause.
"""
from __future__ import annotations

import json
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from pathlib import Path
from types import MappingProxyType, SimpleNamespace

from .files import staged_dir, staged_file, write_text

STAGES = ("preplan", "blueprint", "compile", "plan", "dispatch", "simulate")

Say = Callable[[str], None]  # a progress message for the stage that runs


@dataclass(frozen=True)
class Inputs:
    """What the user gave; the same for every stage."""

    spec: Path
    out: Path
    team: Path | None = None
    video: bool = False


@dataclass(frozen=True)
class StageOutcome:
    files: tuple[str, ...]  # written, relative to OUT
    metrics: Mapping[str, object] = field(default_factory=lambda: MappingProxyType({}))
    notes: tuple[str, ...] = ()  # warnings worth showing, the run goes on
    failure: str | None = None  # the stage ran and wrote its files, but its result is a failure
    failure_file: str | None = None

    def __post_init__(self):
        object.__setattr__(self, "metrics", MappingProxyType(dict(self.metrics)))


class StageError(Exception):
    """A stage could not run: which stage, on which file, and why (one line per problem)."""

    def __init__(self, stage: str, file, problems):
        self.stage, self.file = stage, str(file)
        self.problems = [problems] if isinstance(problems, str) else list(problems)
        super().__init__(f"{stage}: {self.file}: " + "; ".join(self.problems))


# ------------------------------------------------------------------ helpers
def need(inp: Inputs, name: str, stage: str) -> Path:
    """An artefact of an earlier stage that `stage` reads."""
    path = inp.out / name
    if not path.is_file():
        writer = next((s for s, files in PRODUCES.items() if name in files), "an earlier stage")
        raise StageError(stage, path, f"missing (written by the {writer} stage; run from it, or without --from)")
    return path


def read_json(path: Path, stage: str) -> dict:
    try:
        data = json.loads(path.read_text(encoding="utf-8"))
    except OSError as exc:
        raise StageError(stage, path, f"cannot read it: {exc.strerror}") from None
    except (json.JSONDecodeError, UnicodeDecodeError) as exc:
        raise StageError(stage, path, f"not JSON: {exc}") from None
    if not isinstance(data, dict):
        raise StageError(stage, path, "expected a JSON object")
    return data


def compile_program(paths, stage: str):
    """The compiled program of the files, or a StageError with the first errors (file:line:col: code message)."""
    from abpl.driver import compile_paths

    for p in paths:
        if not Path(p).is_file():
            raise StageError(stage, p, "no such file")
    result = compile_paths([str(p) for p in paths])
    if not result.ok or result.program is None:
        lines = []
        for d in result.errors[:5]:
            span = d.to_json()["primary"]["span"]
            lines.append(f"{span.get('file')}:{span.get('line')}:{span.get('column')}: "
                         f"error[{d.code.code}]: {d.message}")
        first = result.errors[0].to_json()["primary"]["span"].get("file") if result.errors else paths[-1]
        raise StageError(stage, first, lines or ["the compiler produced no program"])
    warnings = tuple(f"{d.code.code}: {d.message}" for d in result.diagnostics if d not in result.errors)
    return result.program, warnings


def load_kit(spec: Path, stage: str):
    from ikeabot.preplan.errors import SpecError
    from ikeabot.preplan.spec import load_kit as load

    try:
        return load(spec)
    except SpecError as exc:
        raise StageError(stage, spec, exc.problems) from None


def load_team(path: Path, stage: str):
    """The team file (ikeabot.dispatch.team); its TeamError already says `file: field: problem`."""
    from ikeabot.dispatch.team import TeamError, load_team as load

    try:
        return load(path)
    except TeamError as exc:
        raise StageError(stage, path, str(exc)) from None


# ------------------------------------------------------------------ preplan
def preplan(inp: Inputs, say: Say) -> StageOutcome:
    from ikeabot.preplan.errors import InfeasibleError
    from ikeabot.preplan.output import assembly_dict, dumps
    from ikeabot.preplan.render import render_assembly
    from ikeabot.preplan.score import ScoringParams, params_for
    from ikeabot.preplan.search import plan_assembly
    from ikeabot.preplan.stable import resting_pose

    kit = load_kit(inp.spec, "preplan")
    try:
        result = plan_assembly(kit, params_for(kit, ScoringParams()), say)
    except InfeasibleError as exc:
        raise StageError("preplan", inp.spec, exc.problems) from None
    asm = result.best
    rest = resting_pose(kit, asm)
    data = assembly_dict(kit, asm, -asm.cost, result.time_s, {
        "plausible_assemblies": result.plausible,
        "search_nodes": result.nodes,
        "search_complete": result.complete,
        "rest_up": [round(float(x), 6) + 0.0 for x in rest.up],
        "reorientation": rest.reorientation,
    })
    with staged_file(inp.out / "assembly.png") as tmp:
        render_assembly(kit, asm, tmp, rest.transform)
    write_text(inp.out / "assembly.json", dumps(data))
    notes = () if result.complete else ("the search budget ran out: the assembly is the best found, not proven best",)
    return StageOutcome(("assembly.json", "assembly.png"), {
        "parts": len(data["parts"]), "matings": len(data["matings"]), "score": data["score"],
        "plausible assemblies": result.plausible, "search nodes": result.nodes,
        "reorientation": rest.reorientation or "none"}, notes)


# ------------------------------------------------------------------ blueprint
def assembly_from_json(kit, data: dict, path: Path, stage: str = "blueprint"):
    """The preplanner's Assembly rebuilt from assembly.json (what the blueprint generator reads:
    the parts with their types and poses, base first, and the matings in the order they were made)."""
    import numpy as np

    from ikeabot.preplan.search import Assembly, Mating, Placed

    def bad(where: str, what: str):
        raise StageError(stage, path, f"{where}: {what}")

    parts, matings = data.get("parts"), data.get("matings")
    if not isinstance(parts, dict) or not parts:
        bad("parts", "expected a mapping of part instances")
    if not isinstance(matings, list):
        bad("matings", "expected a list")
    instances = dict(kit.instances)
    placed = {}
    for name, p in parts.items():
        if not isinstance(p, dict) or "type" not in p or "pose" not in p:
            bad(f"parts.{name}", "expected {type, pose}")
        if instances.get(name) != p["type"]:
            bad(f"parts.{name}", f"not an instance of type {p['type']!r} in the part specification")
        try:
            pose = np.asarray(p["pose"], dtype=float)
        except (TypeError, ValueError):
            pose = None
        if pose is None or pose.shape != (4, 4):
            bad(f"parts.{name}.pose", "expected a 4x4 matrix")
        placed[name] = Placed(name, p["type"], pose, b"")
    made = []
    for k, m in enumerate(matings):
        try:
            a, b = (str(m["a"][0]), int(m["a"][1])), (str(m["b"][0]), int(m["b"][1]))
        except (KeyError, IndexError, TypeError, ValueError):
            bad(f"matings[{k}]", "expected {a: [instance, hole], b: [instance, hole]}")
        for inst, hole in (a, b):
            if inst not in placed:
                bad(f"matings[{k}]", f"unknown part {inst!r}")
            if not 0 <= hole < len(kit.part(placed[inst].type).holes):
                bad(f"matings[{k}]", f"{inst} has no hole {hole}")
        made.append(Mating(a, b, m.get("fastener"), 0.0, 0.0))
    if not made:
        bad("matings", "no matings: nothing is assembled")
    order = [made[0].a[0]]  # the base is the part the first mating joins to
    for m in made:
        if m.b[0] not in order:
            order.append(m.b[0])
    order += sorted(set(placed) - set(order))
    return Assembly(tuple(placed[n] for n in order), tuple(made), (), (), -float(data.get("score", 0.0)))


def blueprint(inp: Inputs, say: Say) -> StageOutcome:
    from ikeabot.preplan.blueprint import generate_blueprint
    from ikeabot.preplan.stable import resting_pose

    path = need(inp, "assembly.json", "blueprint")
    kit = load_kit(inp.spec, "blueprint")
    data = read_json(path, "blueprint")
    asm = assembly_from_json(kit, data, path)
    say("resting pose of the assembly")
    rest = resting_pose(kit, asm)
    # one robot of each role, as in the paper: the dispatcher binds the team's robots to the steps
    text = generate_blueprint(kit, asm, rest, spec_name=inp.spec.name, score=-asm.cost)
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
    from abpl.commands.plan import plan_with
    from abpl.backends.recipe import emit_recipe
    from abpl.planner.partial_order import deorder

    path = need(inp, "blueprint.abpl", "plan")
    program, _ = compile_program([path], "plan")
    if not program.goals:
        raise StageError("plan", path, "the blueprint declares no goal, so there is nothing to plan for")
    say("native planner")
    options = SimpleNamespace(planner="native", optimal=False, time_limit=None, memory_limit=None,
                              no_symmetry=False, search="auto")
    outcome = plan_with(program, options)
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
    context the key frames (frames/*.png) and, with --video, run.mp4 (ikeabot.sim.render)."""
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
        report = run_simulation(program, kit, team, Options(video_dir=str(frames) if inp.video else None))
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
PRODUCES = {
    "preplan": ("assembly.json", "assembly.png"), "blueprint": ("blueprint.abpl",),
    "compile": ("domain.pddl", "problem.pddl"), "plan": ("recipe.abpl", "plan.json"),
    "dispatch": ("schedule.json", "schedule.png"), "simulate": ("sim.json", "frames", "run.mp4"),
}
