# One Table 1 row, (0.33 Hz, -10 N, 15 N) along world x, with the periodic compensation.
duration: 30.0
command:
  segments:
  - {duration: 10.0, vx: 0.0}
  - {duration: 10.0, vx: 0.3}
  - {duration: 10.0, vx: 0.7}
disturbance:
  terms:
  - {kind: force, offset: -10.0, amplitude: 15.0, frequency: 0.33, phase: 0.0, direction: [1.0, 0.0, 0.0]}
controller: periodic
