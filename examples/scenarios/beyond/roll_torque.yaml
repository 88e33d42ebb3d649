# Suite "beyond": a torque about world x, 2 N·m sin at 0.4 Hz, trotting at 0.3 m/s for 30 s.
# Judged on the roll-rate error.
duration: 30.0
command:
  segments:
  - {duration: 30.0, vx: 0.3}
disturbance:
  terms:
  - {kind: torque, amplitude: 2.0, frequency: 0.4, direction: [1.0, 0.0, 0.0]}
