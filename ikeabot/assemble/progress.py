"""What a person sees while `ikeabot assemble` runs: one line per stage.

On a terminal (rich): every stage listed from the start, a spinner, the
stage's latest message and its elapsed time on the one that runs, a tick or a
cross when it ends. Elsewhere (a pipe, a log, CI): plain lines, one when a
stage starts, one per message, one when it ends.
"""
from __future__ import annotations

import sys
import time
from typing import Protocol, TextIO


class Progress(Protocol):
    def start(self, stage: str) -> None: ...
    def say(self, message: str) -> None: ...
    def done(self, stage: str, seconds: float, line: str) -> None: ...
    def fail(self, stage: str, seconds: float, line: str) -> None: ...
    def close(self) -> None: ...


class Quiet:
    def start(self, stage): pass
    def say(self, message): pass
    def done(self, stage, seconds, line): pass
    def fail(self, stage, seconds, line): pass
    def close(self): pass


class PlainProgress:
    """Lines like `[3/6] compile: ok in 0.41 s (domain.pddl, problem.pddl)`."""

    MIN_GAP_S = 1.0  # stage messages more frequent than this are dropped (the preplanner's search is chatty)

    def __init__(self, stages, stream: TextIO | None = None):
        self.stages, self.stream = tuple(stages), stream or sys.stderr
        self._last = 0.0

    def _pos(self, stage: str) -> str:
        return f"[{self.stages.index(stage) + 1}/{len(self.stages)}] {stage}"

    def _print(self, text: str) -> None:
        print(text, file=self.stream, flush=True)

    def start(self, stage):
        self._stage = stage
        self._print(f"{self._pos(stage)} ...")

    def say(self, message):
        now = time.monotonic()
        if now - self._last >= self.MIN_GAP_S:
            self._last = now
            self._print(f"      {message}")

    def done(self, stage, seconds, line):
        self._print(f"{self._pos(stage)}: ok in {seconds:.2f} s{f' ({line})' if line else ''}")

    def fail(self, stage, seconds, line):
        self._print(f"{self._pos(stage)}: FAILED after {seconds:.2f} s")

    def close(self):
        pass


class RichProgress:
    """A live table of the stages (rich.progress)."""

    def __init__(self, stages, stream: TextIO | None = None):
        from rich.console import Console
        from rich.progress import Progress as Bar, SpinnerColumn, TextColumn, TimeElapsedColumn

        self.console = Console(file=stream or sys.stderr)
        self.bar = Bar(SpinnerColumn(finished_text=" "), TextColumn("{task.fields[mark]}"),
                       TextColumn("[bold]{task.description:<10}"), TimeElapsedColumn(),
                       TextColumn("{task.fields[message]}", markup=False),
                       console=self.console, transient=False)
        self.tasks = {s: self.bar.add_task(s, start=False, total=1, mark="·", message="") for s in stages}
        self.bar.start()

    def start(self, stage):
        self.current = stage
        self.bar.start_task(self.tasks[stage])
        self.bar.update(self.tasks[stage], mark="▸")

    def say(self, message):
        self.bar.update(self.tasks[self.current], message=message[:90])

    def done(self, stage, seconds, line):
        self.bar.update(self.tasks[stage], completed=1, mark="[green]✓", message=f"{seconds:.2f} s  {line}")
        self.bar.stop_task(self.tasks[stage])

    def fail(self, stage, seconds, line):
        self.bar.update(self.tasks[stage], completed=1, mark="[red]✗", message=line)
        self.bar.stop_task(self.tasks[stage])

    def close(self):
        self.bar.stop()


def make_progress(stages, quiet: bool = False, stream: TextIO | None = None) -> Progress:
    stream = stream or sys.stderr
    if quiet:
        return Quiet()
    if stream.isatty():
        return RichProgress(stages, stream)
    return PlainProgress(stages, stream)
