"""`ikeabot assemble PARTS.yaml [--team TEAM.yaml] -o OUT [--from STAGE] [--until STAGE]`.

Runs preplan → blueprint → compile → plan → dispatch → simulate, each
stage's files in OUT, then writes OUT/report.html. Exit codes: 0 every stage
that ran succeeded (with the simulate stage: the furniture stands
assembled), 1 a stage failed (the message names the stage, the file and the
cause), 2 a bad command line, 3 an internal error.
"""
from __future__ import annotations

import os
import sys
from pathlib import Path

from .stages import STAGES

EXIT_OK, EXIT_USER = 0, 1


def register(subparsers) -> None:
    p = subparsers.add_parser(
        "assemble", help="the whole pipeline: parts → blueprint → plan → schedule → simulation, and a report",
        description="From a part specification to assembled furniture: runs the stages "
                    f"{', '.join(STAGES)}, writes each stage's files into OUT and an HTML report "
                    "(OUT/report.html). See docs/pipeline.md and docs/outputs.md.")
    p.add_argument("spec", metavar="PARTS.yaml", help="part specification (Listing 1 YAML)")
    p.add_argument("-o", "--output", required=True, metavar="OUT", help="output directory")
    p.add_argument("--team", metavar="TEAM.yaml", help="robot team (docs/team.md); default: one delivery and "
                                                       "one assembly robot")
    p.add_argument("--from", dest="first", choices=STAGES, default=STAGES[0],
                   help="start at this stage, reading the earlier stages' files from OUT")
    p.add_argument("--until", dest="last", choices=STAGES, default=STAGES[-1], help="stop after this stage")
    p.add_argument("--video", action="store_true", help="render the simulation as OUT/run.mp4 (slower)")
    p.add_argument("--no-report", action="store_true", help="do not write OUT/report.html")
    p.add_argument("-q", "--quiet", action="store_true", help="no progress display (the summary is still printed)")
    p.set_defaults(func=run, _parser=p)


def run(args) -> int:
    os.environ.setdefault("MUJOCO_GL", "egl")  # headless rendering, before MuJoCo is imported
    from .pipeline import run_pipeline
    from .progress import make_progress
    from .stages import Inputs
    from .summary import error_lines, render_text

    if STAGES.index(args.first) > STAGES.index(args.last):
        args._parser.error(f"--from {args.first} comes after --until {args.last}")
    out = Path(args.output)
    if out.exists() and not out.is_dir():
        print(f"error: {out}: exists and is not a directory", file=sys.stderr)
        return EXIT_USER
    inp = Inputs(Path(args.spec), out, Path(args.team) if args.team else None, bool(args.video))
    progress = make_progress(STAGES[STAGES.index(args.first):STAGES.index(args.last) + 1], args.quiet)
    try:
        record = run_pipeline(inp, args.first, args.last, progress)
    finally:
        progress.close()
    report = None
    if not args.no_report:
        from .report import write_report

        report = write_report(out, record, args.last)
    print(render_text(record, args.last, str(out)))
    if report is not None:
        print(f"  report: {report}")
    problems = error_lines(record)
    for line in problems:
        print(f"error: {line}" if not line.startswith("  ") else line, file=sys.stderr)
    return EXIT_USER if problems else EXIT_OK
