"""One trial: dispatch the recipe on an executor with the trial's noise, without and with recovery.

A trial's seed draws its noise (the physics executor: part poses, grasp
offsets, hole positions, localisation; the timed executor: which steps fail,
at the paper's rates scaled by the noise). It runs twice with that seed:
*without recovery* (one attempt per step, no re-planning; a failed step is
lost and what depends on it never runs) and *with recovery* (retries, then
re-planning; dispatch.execute). Counts are per executed job, in the paper's
three kinds: pickups (pick_up*, pickup*, fetch*), placements and attachments
(attach* counts as both, place*/insert* as a placement, screw* as an
attachment). A placement fails with `missed hole` or `dropped part`, an
attachment with any other cause. On the physics executor a run the dispatcher
finished counts as complete only when the physical end state says so too
(ikeabot.sim.verify, as `ikeabot simulate` judges it); its failed checks are
its causes then. With recovery a retried attachment searches for the hole it
missed (ikeabot.sim.skills.search).
"""
from __future__ import annotations

import fnmatch
from dataclasses import dataclass, field
from functools import lru_cache

PICKUP = ("pick_up*", "pickup*", "fetch*")
PLACE = ("place*", "insert*", "attach*")
ATTACH = ("screw*", "attach*")
PLACEMENT_CAUSES = ("missed hole", "dropped part")
KINDS = ("pickups", "placements", "attachments")


@dataclass(frozen=True)
class TrialConfig:
    blueprint: str
    recipe: str
    team: str | None = None
    assembly: str | None = None
    spec: str | None = None
    noise: str = "paper"  # paper | none | a YAML/JSON file of ikeabot.sim.noise.Noise fields
    executor: str = "timed"  # timed | physics
    max_attempts: int = 3
    max_replans: int = 2


def load_noise(text: str):
    from ikeabot.sim.noise import Noise

    if text == "paper":
        return Noise.paper()
    if text == "none":
        return Noise.none()
    import yaml
    try:
        with open(text) as fh:
            data = yaml.safe_load(fh)
    except OSError as exc:
        raise ValueError(f"--noise {text}: cannot read the file ({exc.strerror or exc})") from None
    except yaml.YAMLError as exc:
        raise ValueError(f"--noise {text}: not valid YAML ({exc})") from None
    return Noise.from_mapping(data, text)


@lru_cache(maxsize=4)
def prepared(config: TrialConfig):
    """(program, team) for a config, compiled once per process."""
    from ikeabot.dispatch.command import compile_program
    from ikeabot.dispatch.team import Team, load_team

    team = load_team(config.team) if config.team else None
    program, problems = compile_program(config.blueprint, config.recipe, team)
    if program is None:
        raise ValueError("\n".join(problems))
    return program, team or Team.from_program(program)


def timed_faults(noise, seed: int):
    """The timed executor's fault model for a noise: the paper's failure rates, scaled by how large the
    hole-position and grasp noise are against the paper preset (none: no faults)."""
    from ikeabot.dispatch.timed import FaultModel
    from ikeabot.sim.noise import Noise

    paper = Noise.paper()
    scale = (noise.hole_pos_m + noise.grasp_offset_m) / (paper.hole_pos_m + paper.grasp_offset_m)
    return FaultModel.paper(seed, scale) if scale > 0 else None


def make_executor(config: TrialConfig, program, team, noise, seed: int):
    """The executor of one run: the physics executor (ikeabot.sim.executor) or the timed one with faults."""
    if config.executor == "physics":
        from ikeabot.sim.executor import PhysicsExecutor
        from ikeabot.sim.kit import kit_from_spec, load_assembly
        return PhysicsExecutor(program, load_assembly(config.assembly, kit_from_spec(config.spec)), team, noise, seed)
    from ikeabot.dispatch.timed import TimedExecutor
    return TimedExecutor.for_team(program, team, faults=timed_faults(noise, seed))


def counts(events) -> dict[str, list[int]]:
    """[ok, total] per kind over the jobs that ended (done or failed) in a run's events."""
    out = {k: [0, 0] for k in KINDS}
    for e in events:
        if e["event"] not in ("done", "failed") or e.get("cause") == "robot stopped":
            continue
        action = e.get("action_name", "")
        ok = e["event"] == "done"
        cause = e.get("cause")

        def add(kind, good):
            out[kind][0] += 1 if good else 0
            out[kind][1] += 1
        if any(fnmatch.fnmatchcase(action, p) for p in PICKUP):
            add("pickups", ok)
        if any(fnmatch.fnmatchcase(action, p) for p in PLACE):
            add("placements", ok or cause not in PLACEMENT_CAUSES)
        if any(fnmatch.fnmatchcase(action, p) for p in ATTACH):
            add("attachments", ok or cause in PLACEMENT_CAUSES)
    return out


@dataclass
class TrialResult:
    seed: int
    without: dict  # {"success", "counts", "causes"}
    with_: dict
    executor: str = "timed"

    def to_json(self) -> dict:
        return {"seed": self.seed, "success": self.with_["success"], "causes": self.with_["causes"]}


def one_run(config: TrialConfig, seed: int, recovery: bool) -> dict:
    """One assembly. An exception inside the executor or dispatcher is a bug, not a trial outcome: it is
    kept as `error` (the command reports it as an internal error) and the run counts as failed."""
    from ikeabot.dispatch.execute import dispatch

    program, team = prepared(config)
    noise = load_noise(config.noise)
    try:
        executor = make_executor(config, program, team, noise, seed)
        result = dispatch(program, team=team, executor=executor,
                          max_attempts=config.max_attempts if recovery else 1,
                          max_replans=config.max_replans if recovery else 0)
    except Exception as exc:  # noqa: BLE001 - reported by the command as an internal error
        import os
        if os.environ.get("IKEABOT_DEBUG"):
            raise
        return {"success": False, "counts": {k: [0, 0] for k in KINDS}, "causes": ["internal error"],
                "makespan_s": None, "error": f"{type(exc).__name__}: {exc}"}
    names = {k + 1: s.action for k, s in enumerate(result.steps)}
    events = [dict(e, action_name=names.get(e.get("step"), "")) for e in result.events]
    causes = sorted({e["cause"] for e in events if e["event"] == "failed" and e.get("cause")})
    success = bool(result.ok and result.goal_met is not False)
    if config.executor == "physics" and success:  # the dispatcher's word checked against physics
        try:
            judged = physics_verdict(program, executor, result)
        except Exception as exc:  # noqa: BLE001 - reported by the command as an internal error
            import os
            if os.environ.get("IKEABOT_DEBUG"):
                raise
            return {"success": False, "counts": counts(events), "causes": causes + ["internal error"],
                    "makespan_s": result.makespan, "error": f"{type(exc).__name__}: {exc}"}
        success = not judged
        causes += judged
    return {"success": success, "counts": counts(events), "causes": causes, "makespan_s": result.makespan}


def physics_verdict(program, executor, result) -> list[str]:
    """What the physical end state says against the run (ikeabot.sim.verify, as `ikeabot simulate`
    judges it: the goal read back from physics, parts in place, upright, nothing dropped, on its feet,
    stable; zero teleports); [] when the furniture stands assembled."""
    from ikeabot.sim.verify import verify

    unstable = getattr(executor, "unstable", None)
    if unstable is not None:
        return ["unstable"]
    verdict = verify(program, executor.mapping, executor.kit, executor.world, executor.crew, result.final_state,
                     settle=executor.settle)
    out = [] if verdict.goal_met else ["goal not met (physics)"]
    out += [f"{c.name} (physics)" for c in verdict.checks if not c.ok]
    if executor.teleports:
        out.append("teleports")
    return out


def run_trial(config: TrialConfig, seed: int) -> TrialResult:
    return TrialResult(seed, one_run(config, seed, False), one_run(config, seed, True), config.executor)


def summary(results: list[TrialResult]) -> dict:
    """OUT/trials.json."""
    def side(key: str) -> dict:
        runs = [getattr(r, key) for r in results]
        out = {"complete": sum(1 for x in runs if x["success"])}
        for kind in KINDS:
            out[kind] = [sum(x["counts"][kind][0] for x in runs), sum(x["counts"][kind][1] for x in runs)]
        return out
    return {"n": len(results), "without_recovery": side("without"), "with_recovery": side("with_"),
            "trials": [r.to_json() for r in results]}


def render_table(data: dict, executor: str, noise: str) -> str:
    n = data["n"]
    lines = [f"{n} trials ({executor} executor, noise {noise})",
             f"{'':18} {'complete':>10} {'pickups':>9} {'placements':>11} {'attachments':>12}"]
    for label, key in (("without recovery", "without_recovery"), ("with recovery", "with_recovery")):
        d = data[key]
        frac = lambda k: f"{d[k][0]}/{d[k][1]}"  # noqa: E731
        lines.append(f"{label:18} {str(d['complete']) + ' of ' + str(n):>10} {frac('pickups'):>9} "
                     f"{frac('placements'):>11} {frac('attachments'):>12}")
    return "\n".join(lines)
