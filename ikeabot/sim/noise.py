"""The noise of a physical run: where reality differs from the model (Section IX's trials).

Shared by the physics executor (which applies it when it builds the scene and
whenever a robot senses) and by `ikeabot trials` (which draws one seed per
trial). Every figure is a standard deviation of a zero-mean normal
distribution, in metres or degrees. `paper()` is the preset called `paper`:
figures of the paper's setting (holes drilled 1.5 mm off per axis of their faces, Vicon
localisation 2 mm, grasps 3 mm off, parts laid out within 1 cm and 3 deg). They
are not fitted to the paper's outcome: with the Torq ring's 4 mm capture the
aligned screw misses about half of the placements, so without recovery a Lack
assembly almost never completes on the physics executor (7 of 100 trials at 863c500,
benchmarks/RESULTS.md, Trials), against the paper's 9 of 12 (44 of 48 placements).
"""
from __future__ import annotations

from dataclasses import asdict, dataclass, fields


@dataclass(frozen=True)
class Noise:
    part_pos_m: float = 0.0  # each part's start position on the floor (x, y)
    part_yaw_deg: float = 0.0  # each part's start heading about the vertical
    grasp_offset_m: float = 0.0  # where along/across the part the fingers close, against the plan
    hole_pos_m: float = 0.0  # each hole's true position against the part file, per axis of its face's plane (drilled off
    # across the face; its mouth stays on the face, so a screwed part still seats flush)
    localization_m: float = 0.0  # error of each robot's and part's sensed position (Vicon in the paper), per reading
    localization_yaw_deg: float = 0.0  # error of each sensed heading, per reading

    @staticmethod
    def none() -> "Noise":
        return Noise()

    @staticmethod
    def paper() -> "Noise":
        return Noise(part_pos_m=0.01, part_yaw_deg=3.0, grasp_offset_m=0.003, hole_pos_m=0.0015,
                     localization_m=0.002, localization_yaw_deg=0.5)

    @staticmethod
    def from_mapping(data, source: str = "noise") -> "Noise":
        """From a parsed YAML/JSON mapping with (a subset of) the field names; ValueError names the field."""
        if not isinstance(data, dict):
            raise ValueError(f"{source}: expected a mapping of {', '.join(f.name for f in fields(Noise))}")
        known = {f.name for f in fields(Noise)}
        values = {}
        for key, value in data.items():
            if key not in known:
                raise ValueError(f"{source}: unknown field {key!r} (expected one of {', '.join(sorted(known))})")
            if isinstance(value, bool) or not isinstance(value, (int, float)) or value < 0:
                raise ValueError(f"{source}: field {key!r} must be a number >= 0, got {value!r}")
            values[key] = float(value)
        return Noise(**values)

    def to_json(self) -> dict:
        return asdict(self)
