# Suite "beyond": a 4 kg load welded to the trunk 5 cm ahead of its origin (physics the MPC's model
# does not know), plus 10 N at 0.5 Hz along world x; the protocol. Judged on the CoM height and vx.
duration: 30.0
command:
  segments:
  - {duration: 10.0, vx: 0.0}
  - {duration: 10.0, vx: 0.3}
  - {duration: 10.0, vx: 0.7}
payload: {mass: 4.0, position: [0.05, 0.0, 0.0]}
disturbance:
  terms:
  - {amplitude: 10.0, frequency: 0.5, direction: [1.0, 0.0, 0.0]}
