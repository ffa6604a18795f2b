# A plaza: two robots cross it east-west while a cart turns on the spot in its middle and
# four pedestrians (social force; one blind to the robots) walk across north-south and
# respawn at their starts. Shows every field of the dynamic bodies (docs/scenarios.md):
#   fuzzynav check examples/scenarios/plaza.yaml
#   fuzzynav run examples/scenarios/plaza.yaml --config continuous --out runs/plaza
#   fuzzynav replay runs/plaza -o plaza.html
name: plaza
description: two robots, a rotating cart on a short back-and-forth path, four pedestrians
arena:
  width: 100.0
  height: 100.0
  walls: true
time_limit: 60.0
seed: 7
robots:
  - name: R1
    start: [10.0, 40.0]
    target: [90.0, 40.0]
  - name: R2
    start: [90.0, 62.0]
    target: [10.0, 62.0]
moving_polygons:
  - name: cart
    vertices: [[-7.0, -3.0], [7.0, -3.0], [7.0, 3.0], [-7.0, 3.0]]  # body frame [units]
    path: [[50.0, 44.0], [50.0, 58.0]]
    speeds: [0.2]            # fraction of v_max
    heading: 0.0             # deg at t = 0
    angular_speed: 30.0      # deg/s, counter-clockwise
pedestrians:
  - name: H1
    start: [30.0, 5.0]
    goal: [30.0, 95.0]
    preferred_speed: 2.2
  - name: H2
    start: [70.0, 95.0]
    goal: [70.0, 5.0]
    preferred_speed: 2.6
  - name: H3
    start: [40.0, 95.0]
    goal: [[40.0, 75.0], [25.0, 5.0]]   # two goals, visited in order
    preferred_speed: 2.0
    sees_robots: false                  # blind: does not give way to robots
  - name: H4
    start: [62.0, 5.0]
    goal: [62.0, 95.0]
    preferred_speed: 2.4
    max_speed: 3.0
    respawn: true
