# Suite "beyond": 15 N at 0.4 Hz along world x, switched off as a step at t = 15 s; the protocol.
duration: 30.0
command:
  segments:
  - {duration: 10.0, vx: 0.0}
  - {duration: 10.0, vx: 0.3}
  - {duration: 10.0, vx: 0.7}
disturbance:
  terms:
  - {amplitude: 15.0, frequency: 0.4, end_time: 15.0, direction: [1.0, 0.0, 0.0]}
