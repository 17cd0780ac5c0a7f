"""`ikeabot simulate BLUEPRINT RECIPE --assembly assembly.json --spec parts.yaml [--team TEAM.yaml]
-o OUT [--video] [--no-frames] [--seed S] [--noise paper|none|FILE] [--json] [--sequential]`.

Builds the MuJoCo scene of the kit with one youBot per team entry, lets the dispatcher run the
recipe on the physics executor, verifies the result from physics and writes OUT/sim.json and the
key frames OUT/frames/*.png (start, each step's end, end; rendered headless, small and fast; none
without a GL context, which the run reports), and with --video OUT/run.mp4. Exit codes: 0 assembled and verified; 1 a problem
with the input (compile errors, a bad assembly.json, spec or team file, a kit lacking a part of
the blueprint) or a run that failed (a step failed, the goal is not met in the physical state, a
check failed), with the cause on stderr; 3 an internal error (ikeabot.cli reports it).
"""
from __future__ import annotations

import json
import sys
from pathlib import Path

EXIT_OK, EXIT_USER = 0, 1


def register(subparsers) -> None:
    p = subparsers.add_parser(
        "simulate", help="assemble the kit with youBots in MuJoCo and verify the result from physics",
        description="Builds a MuJoCo scene of the kit (parts on the floor, one KUKA youBot with its Torq tool per "
                    "robot of the team), runs the recipe through the dispatcher with robots acting concurrently "
                    "in one physics world (no teleports: everything moves through actuators), reads the "
                    "assembled state back from physics, evaluates the blueprint's goal on it and writes "
                    "OUT/sim.json.")
    p.add_argument("blueprint", help="ABPL blueprint (e.g. from `ikeabot preplan`)")
    p.add_argument("recipe", help="ABPL recipe for the blueprint (e.g. `abplc plan BLUEPRINT --emit recipe`)")
    p.add_argument("--assembly", required=True, help="assembly.json from `ikeabot preplan` (target poses and matings)")
    p.add_argument("--spec", required=True, help="the part specification (Listing 1 YAML): shapes, holes, masses")
    p.add_argument("--team", metavar="TEAM.yaml", help="team file (default: the blueprint's robots)")
    p.add_argument("-o", "--output", required=True, metavar="OUT",
                   help="output directory for sim.json, the key frames (OUT/frames/*.png) and the video")
    p.add_argument("--video", action="store_true", help="also write OUT/run.mp4 (headless; slow in software GL)")
    p.add_argument("--no-frames", action="store_true", help="render no key frames")
    p.add_argument("--seed", type=int, default=0, help="seed of the trial's noise (default 0)")
    p.add_argument("--noise", default="none", metavar="paper|none|FILE",
                   help="where reality differs from the model: none (default), paper, or a YAML/JSON file of "
                        "ikeabot.sim.noise.Noise fields")
    p.add_argument("--platform", action="store_true", help="put the base part on the raised platform (Section IX)")
    p.add_argument("--recover", action="store_true", help="let the dispatcher retry failed steps and re-plan")
    p.add_argument("--json", action="store_true", help="print sim.json on stdout too")
    p.add_argument("--sequential", action="store_true",
                   help="step physics and the controllers one after the other on one core (default: pipelined, "
                        "the physics of a tick on a second thread while the controllers compute the next "
                        "command from the state at the tick boundary: one tick, 20 ms, of sensing latency)")
    p.set_defaults(func=run)


def load_noise(text: str):
    from .noise import Noise

    if text == "none":
        return Noise.none()
    if text == "paper":
        return Noise.paper()
    import yaml

    try:
        data = yaml.safe_load(Path(text).read_text(encoding="utf-8"))
    except OSError as exc:
        raise ValueError(f"--noise {text}: cannot read it ({exc.strerror or exc}); expected paper, none or a file")
    except yaml.YAMLError as exc:
        raise ValueError(f"--noise {text}: not YAML ({exc})")
    return Noise.from_mapping(data, text)


def run(args) -> int:
    from ikeabot.dispatch.command import compile_program
    from ikeabot.dispatch.team import Team, TeamError, load_team

    from .execute import Options, simulate
    from .kit import KitError, kit_from_spec, load_assembly
    from .mapping import build_mapping
    from .scene import Layout

    def fail(lines) -> int:
        for line in lines:
            print(f"error: {line}", file=sys.stderr)
        return EXIT_USER

    try:
        noise = load_noise(args.noise)
        team = load_team(args.team) if args.team else None
    except (ValueError, TeamError) as exc:
        return fail([str(exc)])
    program, problems = compile_program(args.blueprint, args.recipe, team)
    if program is None:
        return fail(problems)
    if team is None:
        team = Team.from_program(program)
    if not team.robots:
        return fail([f"{args.blueprint}: the blueprint has no robot objects and no --team was given"])
    try:
        kit = load_assembly(args.assembly, kit_from_spec(args.spec))
        build_mapping(program, kit)
    except KitError as exc:
        return fail(exc.problems)
    out = Path(args.output)
    try:
        out.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        return fail([f"{out}: cannot create the output directory ({exc.strerror or exc})"])
    options = Options(seed=args.seed, noise=noise, layout=Layout(platform=args.platform), recover=args.recover,
                      frames_dir=None if args.no_frames else str(out / "frames"),
                      video_dir=str(out) if args.video else None, pipelined=not args.sequential)
    report = simulate(program, kit, team, options)
    data = report.to_json()
    (out / "sim.json").write_text(json.dumps(data, indent=2) + "\n", encoding="utf-8")
    if args.json:
        print(json.dumps(data, indent=2))
    else:
        print(report.render_text())
    print(f"simulate: wrote {out / 'sim.json'}" + (f", {report.render['message']}" if report.render else ""),
          file=sys.stderr)
    if not report.success:
        return fail(report.causes or ["the run failed"])
    return EXIT_OK
