# A bookshelf with three fixed shelves on wooden dowels (8 mm x 30 mm).
# Each side panel has two dowel holes per shelf on its inner face; each shelf
# two in each end. Dowels are parts: twelve identical instances, which the
# search treats as interchangeable. They sit half inside the drilled holes,
# which the box geometry of the panels does not model, so dowels are not
# collision-checked (`collides: false`).
parts: {side: 2, shelf: 3, dowel: 12}
hole_diameters: [0.008]

side: {
  box: [0.30, 0.018, 1.00],    # depth x thickness x height, frame at one corner
  center: [0.15, 0.009, 0.50],
  holes: [
           {diameter: 0.008, kind: panel, mates_with: [dowel], position: [0.075, 0.018, 0.059], direction: [0, -1, 0]},
           {diameter: 0.008, kind: panel, mates_with: [dowel], position: [0.225, 0.018, 0.059], direction: [0, -1, 0]},
           {diameter: 0.008, kind: panel, mates_with: [dowel], position: [0.075, 0.018, 0.509], direction: [0, -1, 0]},
           {diameter: 0.008, kind: panel, mates_with: [dowel], position: [0.225, 0.018, 0.509], direction: [0, -1, 0]},
           {diameter: 0.008, kind: panel, mates_with: [dowel], position: [0.075, 0.018, 0.959], direction: [0, -1, 0]},
           {diameter: 0.008, kind: panel, mates_with: [dowel], position: [0.225, 0.018, 0.959], direction: [0, -1, 0]} ]
}

shelf: {
  box: [0.30, 0.60, 0.018],    # depth x width x thickness
  center: [0.15, 0.30, 0.009],
  holes: [
           {diameter: 0.008, kind: panel, mates_with: [dowel], position: [0.075, 0.0, 0.009], direction: [0, 1, 0]},
           {diameter: 0.008, kind: panel, mates_with: [dowel], position: [0.225, 0.0, 0.009], direction: [0, 1, 0]},
           {diameter: 0.008, kind: panel, mates_with: [dowel], position: [0.075, 0.6, 0.009], direction: [0, -1, 0]},
           {diameter: 0.008, kind: panel, mates_with: [dowel], position: [0.225, 0.6, 0.009], direction: [0, -1, 0]} ]
}

dowel: {
  file: dowel.ply,             # 8 mm x 30 mm, centred on the origin along x
  center: [0.0, 0.0, 0.0],
  collides: false,
  # both holes sit where the two panel surfaces meet: the dowel's middle
  holes: [ {diameter: 0.008, kind: dowel, mates_with: [panel], position: [0, 0, 0], direction: [1, 0, 0]},
           {diameter: 0.008, kind: dowel, mates_with: [panel], position: [0, 0, 0], direction: [-1, 0, 0]} ]
}
