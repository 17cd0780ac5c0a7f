# A chair with a back. Four round legs (OBJ meshes) screw into the underside
# of the seat; the back rest stands on the rear of the seat on two dowel
# screws. One screw hole per leg leaves its rotation free (it is round); the
# back's second hole resolves its rotation.
parts: {seat: 1, leg: 4, back: 1}
base_part: seat   # built on the seat, as the Lack table on its top (the back is a little larger)
layout:   # (docs/sim.md, Every kit)
  gap: 0.5     # the parts wait 0.5 m apart, 1.8 m from the seat: the delivery robot picking a leg from the
  front: 1.8   # seat's side of the row then stands out of the way of every stance at the seat (skills.parking's
  # wait distance, 1.4 m, plus the pick's 0.4 m reach) while the assembly robot screws the leg before in
  # (0.9 m: the two robots blocked each other there)
  support: {at: [0.911, -1.45], size: [0.35, 0.10, 0.16], for: [back]}
  # a fixed box in the cell on which the delivery robot sets the back down for the two robots to take it
  # by its upright edges (the back's place, 0.48 m up, is out of reach of any grip taken on the floor:
  # docs/robots.md, team place); 1.24 m behind where the back's place is once the chair is flipped onto its
  # legs (the seat's centre then 0.91 m along x), clear of the flip's robots
attach_parts: {double_screw: 6}
hole_diameters: [0.006]
attach_diameters: {double_screw: 0.006}

seat: {
  file: seat.xml,
  center: [0.225, 0.225, 0.015],
  holes: [ {diameter: double_screw, position: [0.04, 0.04, 0.0], direction: [0, 0, 1]},
           {diameter: double_screw, position: [0.41, 0.04, 0.0], direction: [0, 0, 1]},
           {diameter: double_screw, position: [0.04, 0.41, 0.0], direction: [0, 0, 1]},
           {diameter: double_screw, position: [0.41, 0.41, 0.0], direction: [0, 0, 1]},
           {diameter: double_screw, position: [0.10, 0.435, 0.03], direction: [0, 0, -1]},
           {diameter: double_screw, position: [0.35, 0.435, 0.03], direction: [0, 0, -1]} ]
}

leg: {
  file: leg.obj,          # round leg: radius 0.02 m, 0.45 m long along x
  center: [0.225, 0.0, 0.0],
  holes: [ {diameter: double_screw, position: [0.0, 0.0, 0.0], direction: [1, 0, 0]} ]
}

back: {
  box: [0.45, 0.03, 0.50], # back rest, frame at one corner
  center: [0.225, 0.015, 0.25],
  holes: [ {diameter: double_screw, position: [0.10, 0.015, 0.0], direction: [0, 0, 1]},
           {diameter: double_screw, position: [0.35, 0.015, 0.0], direction: [0, 0, 1]} ]
}
