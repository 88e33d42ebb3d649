# The experiment protocol without disturbance: trot 10 s each at 0, 0.3 and 0.7 m/s.
duration: 30.0
gait:
  kind: trot
command:
  segments:
  - {duration: 10.0, vx: 0.0}
  - {duration: 10.0, vx: 0.3}
  - {duration: 10.0, vx: 0.7}
