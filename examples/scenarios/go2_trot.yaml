# The Unitree Go2 trotting 10 s each at 0, 0.5 and 1.0 m/s (its profile: drake_a1.robots.PROFILES).
robot: go2
duration: 30.0
gait:
  kind: trot
command:
  segments:
  - {duration: 10.0, vx: 0.0}
  - {duration: 10.0, vx: 0.5}
  - {duration: 10.0, vx: 1.0}
