# Suite "beyond": 15 N along world x whose frequency drifts from 0.25 to 0.8 Hz over the 30 s
# (a linear chirp, 0.55 / 30 Hz/s); the protocol.
duration: 30.0
command:
  segments:
  - {duration: 10.0, vx: 0.0}
  - {duration: 10.0, vx: 0.3}
  - {duration: 10.0, vx: 0.7}
disturbance:
  terms:
  - {amplitude: 15.0, frequency: 0.25, frequency_rate: 0.018333333333333333, direction: [1.0, 0.0, 0.0]}
