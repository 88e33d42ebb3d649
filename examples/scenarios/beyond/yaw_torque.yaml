# Suite "beyond" (drake-a1 cases beyond): a torque about world z, 3 N·m sin at 0.5 Hz, trotting at
# 0.3 m/s for 30 s. Judged on the yaw-rate error.
duration: 30.0
command:
  segments:
  - {duration: 30.0, vx: 0.3}
disturbance:
  terms:
  - {kind: torque, amplitude: 3.0, frequency: 0.5, direction: [0.0, 0.0, 1.0]}
