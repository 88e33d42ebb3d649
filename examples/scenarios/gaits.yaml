# Gait switches at 0.3 m/s: trot, walk, bound, trot again, 5 s each; each segment's gait begins at
# the end of the running gait's cycle (docs/method.md, "Gaits").
duration: 20.0
gait:
  kind: trot
command:
  segments:
  - {duration: 5.0, vx: 0.3}
  - {duration: 5.0, vx: 0.3, gait: {kind: walk}}
  - {duration: 5.0, vx: 0.3, gait: {kind: bound}}
  - {duration: 5.0, vx: 0.3, gait: {kind: trot}}
