# Suite "beyond": 15 N along world x at 0.33 Hz, then at 0.6 Hz from t = 15 s (a step in
# frequency); the protocol.
duration: 30.0
command:
  segments:
  - {duration: 10.0, vx: 0.0}
  - {duration: 10.0, vx: 0.3}
  - {duration: 10.0, vx: 0.7}
disturbance:
  terms:
  - {amplitude: 15.0, frequency: 0.33, end_time: 15.0, direction: [1.0, 0.0, 0.0]}
  - {amplitude: 15.0, frequency: 0.6, start_time: 15.0, direction: [1.0, 0.0, 0.0]}
