"""`ikeabot trials BLUEPRINT RECIPE --n N --noise paper|none|FILE --seed S -o OUT [...]`.

Runs N noisy assemblies without and with recovery, prints the paper's table
(Section IX) and writes OUT/trials.json. Exit 0 when the trials ran (whatever
their outcome), 1 on bad input, 3 when the executor or dispatcher raised in a
trial (a bug; the trial counts as failed with cause `internal error`).
"""
from __future__ import annotations

import json
import os
import sys
from pathlib import Path

EXIT_OK, EXIT_USER, EXIT_INTERNAL = 0, 1, 3


def register(subparsers) -> None:
    p = subparsers.add_parser(
        "trials", help="repeated noisy assemblies, without and with recovery (the paper's Section IX table)",
        description="Runs N assemblies of the recipe with noise (one seed per trial), once without recovery and "
                    "once with retries and re-planning, and writes OUT/trials.json.")
    p.add_argument("blueprint")
    p.add_argument("recipe")
    p.add_argument("--assembly", help="assembly.json from the preplanner (physics executor)")
    p.add_argument("--spec", help="part specification (physics executor)")
    p.add_argument("--team", help="team file (default: the blueprint's robots)")
    p.add_argument("--n", type=int, default=12, help="number of trials (default 12, as in the paper)")
    p.add_argument("--noise", default="paper", help="paper, none, or a YAML file of noise figures (default paper)")
    p.add_argument("--seed", type=int, default=0, help="seed of the first trial (trial k uses seed + k)")
    p.add_argument("--executor", choices=("auto", "physics", "timed"), default="auto",
                   help="auto: the MuJoCo executor when ikeabot.sim provides it, else the timed one")
    p.add_argument("--workers", type=int, default=2, help="local processes (default 2)")
    p.add_argument("--ray", metavar="auto|ADDRESS", help="run the trials on a Ray cluster")
    p.add_argument("--max-attempts", type=int, default=3)
    p.add_argument("--max-replans", type=int, default=2)
    p.add_argument("-o", "--output", required=True, help="output directory (OUT/trials.json)")
    p.set_defaults(func=run)


def physics_available() -> bool:
    try:
        from ikeabot.sim.executor import PhysicsExecutor  # noqa: F401
    except ImportError:
        return False
    return True


def run(args) -> int:
    from .pool import run_local, run_ray
    from .run import TrialConfig, load_noise, prepared, render_table, summary

    def fail(msg: str) -> int:
        for line in msg.splitlines():
            print(f"error: {line}", file=sys.stderr)
        return EXIT_USER

    if args.n < 1:
        return fail(f"--n {args.n}: expected at least 1 trial")
    if args.workers < 1:
        return fail(f"--workers {args.workers}: expected at least 1")
    executor = args.executor
    if executor == "auto":
        executor = "physics" if physics_available() and args.assembly and args.spec else "timed"
    elif executor == "physics" and not (args.assembly and args.spec):
        return fail("--executor physics needs --assembly and --spec (the kit the robots assemble)")
    if executor == "physics" and not physics_available():
        return fail("--executor physics: the MuJoCo executor (ikeabot.sim.executor.PhysicsExecutor) is not available")
    config = TrialConfig(args.blueprint, args.recipe, args.team, args.assembly, args.spec, args.noise, executor,
                         args.max_attempts, args.max_replans)
    try:
        load_noise(args.noise)
        prepared(config)
    except ValueError as exc:
        return fail(str(exc))
    seeds = [args.seed + k for k in range(args.n)]
    results = run_ray(config, seeds, args.ray) if args.ray else run_local(config, seeds, args.workers)
    data = summary(results)
    out = Path(args.output)
    out.mkdir(parents=True, exist_ok=True)
    tmp = out / ".trials.json.tmp"
    tmp.write_text(json.dumps(data, indent=2) + "\n")
    os.replace(tmp, out / "trials.json")
    print(render_table(data, executor, args.noise), flush=True)
    print(f"wrote {out / 'trials.json'}", file=sys.stderr)
    errors = [(r.seed, run["error"]) for r in results for run in (r.without, r.with_) if run.get("error")]
    if errors:
        seed, text = errors[0]
        print(f"ikeabot: internal error in the {executor} executor in {len(errors)} run(s) (first: seed {seed}: "
              f"{text}); this is a bug in ikeabot, rerun with IKEABOT_DEBUG=1 for a traceback", file=sys.stderr)
        return EXIT_INTERNAL
    return EXIT_OK
