# Four robots: two delivery and two assembly robots. `deliverer` and `assembler` are the
# blueprint's (tests/dispatch/data/lack_team_blueprint.abpl); `deliverer_2` and `assembler_2`
# are added to it as `object NAME(TYPE) {}`. Robot arguments are interchangeable by type and
# role, so the recipe written for two robots is shared by four.
robots:
  - name: deliverer
    role: delivery
    type: DeliveryRobot
    start: [-0.8, -1.0, 90]
  - name: deliverer_2
    role: delivery
    type: DeliveryRobot
    start: [-0.8, 1.0, -90]
  - name: assembler
    role: assembly
    type: AssemblyRobot
    tools: [torq]
    start: [0.8, -1.0, 90]
  - name: assembler_2
    role: assembly
    type: AssemblyRobot
    tools: [torq]
    speed: 1.0
    start: [0.8, 1.0, -90]
