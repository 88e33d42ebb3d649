# Suite "beyond": two frequencies along world x, 15 N at 0.33 Hz + 8 N at 1.0 Hz; the protocol.
duration: 30.0
command:
  segments:
  - {duration: 10.0, vx: 0.0}
  - {duration: 10.0, vx: 0.3}
  - {duration: 10.0, vx: 0.7}
disturbance:
  terms:
  - {amplitude: 15.0, frequency: 0.33, direction: [1.0, 0.0, 0.0]}
  - {amplitude: 8.0, frequency: 1.0, direction: [1.0, 0.0, 0.0]}
