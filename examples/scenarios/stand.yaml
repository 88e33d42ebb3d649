# Standing on four feet for 10 s at the commanded CoM height.
duration: 10.0
gait:
  kind: stand
command:
  segments:
  - {duration: 10.0}
