# A bench: a seat plank on two trestle panels, braced by a stretcher.
# Each trestle screws into the plank's underside with two screws in its top
# edge; the stretcher (an STL mesh) joins the trestles' inner faces. A
# trestle is symmetric except for its stretcher hole, so only the geometry
# of the stretcher tells the preplanner which way each trestle must face.
parts: {top: 1, trestle: 2, stretcher: 1}
layout: {as_built: [trestle], gap: 0.95, front: 1.8}   # the trestles wait standing as they stand on the upside-down top,
# screw edge down: the grasp on an edge slanted down (the wrist's load least) then serves at the place too
# (standing the other way up, the taker's grasp would be slanted up there, past the wrist's range); 0.95 m
# apart, as a robot takes a panel by an upright edge from in its plane, its base 0.45-0.75 m beyond the edge,
# and the hand-off has one robot at each edge; 1.8 m from the top, as the chair's parts: the delivery robot
# holding the second trestle up there is out of the way of the stances at the top (docs/sim.md, Every kit)
attach_parts: {double_screw: 6}
hole_diameters: [0.006]
attach_diameters: {double_screw: 0.006}

top: {
  file: top.xml,
  center: [0.60, 0.175, 0.02],
  holes: [ {diameter: double_screw, position: [0.12, 0.10, 0.0], direction: [0, 0, 1]},
           {diameter: double_screw, position: [0.12, 0.25, 0.0], direction: [0, 0, 1]},
           {diameter: double_screw, position: [1.08, 0.10, 0.0], direction: [0, 0, 1]},
           {diameter: double_screw, position: [1.08, 0.25, 0.0], direction: [0, 0, 1]} ]
}

trestle: {
  box: [0.04, 0.35, 0.45],   # panel: 0.04 thick, 0.35 deep, 0.45 high
  center: [0.02, 0.175, 0.225],
  holes: [ {diameter: double_screw, position: [0.02, 0.10, 0.45], direction: [0, 0, -1]},
           {diameter: double_screw, position: [0.02, 0.25, 0.45], direction: [0, 0, -1]},
           {diameter: double_screw, position: [0.04, 0.175, 0.15], direction: [-1, 0, 0]} ]
}

stretcher: {
  file: stretcher.stl,       # 0.92 x 0.05 x 0.05 m rail
  center: [0.46, 0.025, 0.025],
  holes: [ {diameter: double_screw, position: [0.0, 0.025, 0.025], direction: [1, 0, 0]},
           {diameter: double_screw, position: [0.92, 0.025, 0.025], direction: [-1, 0, 0]} ]
}
