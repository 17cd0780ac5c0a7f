# The paper's team (Section IX): two KUKA youBots, one delivering legs, one screwing them in.
# For a blueprint on stdlib `assembly` that declares `deliverer` and `assembler`
# (tests/dispatch/data/lack_team_blueprint.abpl). Durations: the paper's (docs/dispatch.md).
robots:
  - name: deliverer
    role: delivery
    type: DeliveryRobot
    tools: []
    speed: 1.0
    start: [-0.8, -1.0, 90]
  - name: assembler
    role: assembly
    type: AssemblyRobot
    tools: [torq]
    speed: 1.0
    start: [0.8, -1.0, 90]
