# Suite "beyond": 15 N at 0.33 Hz along world x, phase 1.0 rad, switched on as a step at t = 10 s;
# the protocol.
duration: 30.0
command:
  segments:
  - {duration: 10.0, vx: 0.0}
  - {duration: 10.0, vx: 0.3}
  - {duration: 10.0, vx: 0.7}
disturbance:
  terms:
  - {amplitude: 15.0, frequency: 0.33, phase: 1.0, start_time: 10.0, direction: [1.0, 0.0, 0.0]}
