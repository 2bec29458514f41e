# Two persons in the same orange vest (the watchers cannot tell them apart
# by colour: they associate blobs with tracks, perception/association.h)
# walk past each other along the north-east side of the paper cell, twice, while
# the formation carries its loads, then both wait in the east, clear of the
# work. The watchers are the west pair (paper_west_watchers.yaml): from each
# one passes in front of the other.
# The watchers must keep one track per person (a swap is logged as
# track_swap and counted in summary.json's perception.id_swaps):
# tests/runner/look_alike_test.cc. Not a shipped scenario: with the
# watchers' estimates the protective rule is short for about 0.1 s while
# moving (where a one-view estimate jumps to a two-view one), which the
# verdict reports; the protective family's scenarios must not be.
base: ../../scenarios/paper_west_watchers.yaml
scenario: look_alike_crossing
duration: 110.0
safety: {method: protective, impedance: ~}
operator: ~
operators:
  - name: ana
    vest: orange
    start: [5.5, 4.6]
    stature: 1.75
    ramp_time: 0.8
    script:
      - {pause: 3.0}
      - {walk_to: [0.5, 4.6], speed: 1.2}    # west; passes cleo at about x = 3
      - {pause: 4.0}
      - {walk_to: [5.5, 4.6], speed: 1.0}    # back east; they pass again
      - {pause: 2.0}
      - {walk_to: [6.4, 5.0], speed: 1.0}    # waits in the north-east corner, clear of the work
  - name: cleo
    vest: orange
    start: [0.5, 5.2]
    stature: 1.65
    ramp_time: 0.8
    script:
      - {pause: 3.0}
      - {walk_to: [5.5, 5.2], speed: 1.2}    # east, 0.6 m north of ana's line
      - {pause: 4.0}
      - {walk_to: [0.5, 5.2], speed: 1.0}    # back west
      - {pause: 2.0}
      - {walk_to: [5.6, 1.8], speed: 1.0}    # waits further south
