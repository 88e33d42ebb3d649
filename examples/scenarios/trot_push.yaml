# The protocol under a constant 10 N push along world x at the trunk origin, no compensation.
duration: 30.0
command:
  segments:
  - {duration: 10.0, vx: 0.0}
  - {duration: 10.0, vx: 0.3}
  - {duration: 10.0, vx: 0.7}
disturbance:
  terms:
  - {kind: force, offset: 10.0, direction: [1.0, 0.0, 0.0]}
