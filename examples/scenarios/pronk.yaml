# A pronk in place: all four feet together, then a flight of 0.156 s, for 10 s.
duration: 10.0
gait:
  kind: pronk
command:
  segments:
  - {duration: 10.0}
