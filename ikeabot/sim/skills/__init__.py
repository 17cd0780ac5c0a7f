"""What the robots can do: one controller per module, each `tick(t) -> Status` (status.py).

Skills: navigate (A* on a grid + reciprocal avoidance), reach (planned posture + damped least
squares on mj_jac, MoveJoints), grasp (Grasp, Release, Open), handoff (HandOff), screw (Screw),
place (Place), place_team (TeamTrack, Seat, team_place: two robots place one panel), flip (Flip),
tool (ToolUndock, ToolDock). actions.py composes them into the action state machines
the physics executor runs per job: pick_up, hand_off, attach, flip, tool_undock, tool_dock.

Contract for the executor: build each action from plain data (robot handles, body ids, weld names,
hole frames in the part's frame), tick every running action once per control step (the skills are
tested at 50 Hz, 10 physics steps of 2 ms; they use the `t` they are given, so any fixed period
works), and step the world between ticks. A Status that is not running is final. Skills write only
`data.ctrl`, `data.eq_active` and the relpose in `model.eq_data` of the welds they switch.
"""
