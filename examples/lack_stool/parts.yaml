# The paper's stool / two-level table: two half-height Lack tables stacked.
# The lower table's top (`shelf`) has holes on both faces: its own legs screw
# into one face (double screws), the upper table's legs (`post`, drilled at
# both ends) take cam bolts into the other, and the upper top (`seat`) sits
# on the posts. Posts and legs look alike; only their holes tell the
# preplanner where each goes. One seat hole is set 75 mm in from its corner
# (so is the matching shelf hole): the pattern has no mirror symmetry, so the
# seat cannot be bolted face to face onto the shelf.
parts: {seat: 1, shelf: 1, leg: 4, post: 4}
attach_parts: {double_screw: 4, cam_bolt: 8}
hole_diameters: [0.006, 0.008]
attach_diameters: {double_screw: 0.006, cam_bolt: 0.008}

seat: {
  file: board.xml,
  center: [0.2755, 0.2755, 0.025],
  holes: [ {diameter: cam_bolt, position: [0.026, 0.026, 0.050], direction: [0, 0, -1]},
           {diameter: cam_bolt, position: [0.525, 0.026, 0.050], direction: [0, 0, -1]},
           {diameter: cam_bolt, position: [0.026, 0.525, 0.050], direction: [0, 0, -1]},
           {diameter: cam_bolt, position: [0.450, 0.525, 0.050], direction: [0, 0, -1]} ]
}

shelf: {
  file: board.xml,
  center: [0.2755, 0.2755, 0.025],
  holes: [ {diameter: double_screw, position: [0.026, 0.026, 0.050], direction: [0, 0, -1]},
           {diameter: double_screw, position: [0.525, 0.026, 0.050], direction: [0, 0, -1]},
           {diameter: double_screw, position: [0.026, 0.525, 0.050], direction: [0, 0, -1]},
           {diameter: double_screw, position: [0.525, 0.525, 0.050], direction: [0, 0, -1]},
           {diameter: cam_bolt, position: [0.026, 0.026, 0.0], direction: [0, 0, 1]},
           {diameter: cam_bolt, position: [0.525, 0.026, 0.0], direction: [0, 0, 1]},
           {diameter: cam_bolt, position: [0.026, 0.525, 0.0], direction: [0, 0, 1]},
           {diameter: cam_bolt, position: [0.450, 0.525, 0.0], direction: [0, 0, 1]} ]
}

leg: {
  file: short_leg.xml,
  center: [0.100, 0.025, 0.025],
  holes: [ {diameter: double_screw, position: [0.0, 0.025, 0.025], direction: [1, 0, 0]} ]
}

post: {
  file: short_leg.xml,
  center: [0.100, 0.025, 0.025],
  holes: [ {diameter: cam_bolt, position: [0.0, 0.025, 0.025], direction: [1, 0, 0]},
           {diameter: cam_bolt, position: [0.200, 0.025, 0.025], direction: [-1, 0, 0]} ]
}
