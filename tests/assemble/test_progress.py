"""The progress display: rich on a terminal, plain lines elsewhere, nothing with -q."""
from __future__ import annotations

import io

from ikeabot.assemble.progress import PlainProgress, Quiet, RichProgress, make_progress


class Terminal(io.StringIO):
    def isatty(self) -> bool:
        return True


def drive(progress):
    progress.start("plan")
    progress.say("native planner")
    progress.done("plan", 0.25, "recipe.abpl")
    progress.start("dispatch")
    progress.fail("dispatch", 1.5, "step 3 can never become executable")
    progress.close()


def test_choice_of_display():
    assert isinstance(make_progress(["plan"], stream=io.StringIO()), PlainProgress)
    assert isinstance(make_progress(["plan"], quiet=True, stream=Terminal()), Quiet)
    rich = make_progress(["plan"], stream=Terminal())
    assert isinstance(rich, RichProgress)
    rich.close()


def test_plain_lines():
    stream = io.StringIO()
    drive(PlainProgress(["plan", "dispatch"], stream))
    assert stream.getvalue().splitlines() == [
        "[1/2] plan ...", "      native planner", "[1/2] plan: ok in 0.25 s (recipe.abpl)",
        "[2/2] dispatch ...", "[2/2] dispatch: FAILED after 1.50 s"]


def test_rich_display_ends_with_every_stage_marked():
    stream = Terminal()
    drive(RichProgress(["plan", "dispatch"], stream))
    text = stream.getvalue()
    assert "✓" in text and "✗" in text and "recipe.abpl" in text and "step 3 can never become executable" in text
