# The paper's cell (Lippi & Marino, MED 2018, Section V), laid out by safecell.
#
# Three workers (Comau Smart5 SiX on 2-DOF holonomic bases) carry a load in a
# fixed triangular formation: picked at PS1, deposited at DS, then a second
# pick at PS2 deposited at DS. Robot 1 (wo1) is the leader. An operatÿr works
# at base station BS1 and later walks to BS2. Two watcher cameras look over
# the cell from opposite corners (used once the watchers are built).
#
# Layout (world frame: x east, y north, z up; metres; floor 16 x 12 m
# centred at the origin; the load's top face is at 0.85 m on a station and
# 1.10 m while carried; the operator's chest point is at 1.31 m):
#
#    y
#    5 |                   BS1 (0.5, 4.8)  <- the operator works here
#    2 |  PS1 (-3, 1.8)
#    0 |          `.                  DS (3, 0)
#   -1 |             `.  w1 ð(1.56, -0.83) /
#   -2 |  PS2 (-3, -1.8)  w2 (-1.56, -2.63)
#   -5 |                             BS2 (1.5, -4.8)     (6.5, -5) <- she leaves
#      +-------------------------------------------------------> x
#        -8      -4       0       4       8
#
# The robots stand around the load at 90, 210 and 330 degrees of the load
# frame; a station (0.7 x 0.7 m top) enters and leaves the formation only
# through the gaps at 30, 150 and 270 degrees, so every carry has a corner:
# PS1 -> w1 -> DS, DS -> w2 -> PS2, PS2 -> w2 -> DS.
# Nominal task (70 s): grasp load1 at PS1 (0-2 s), carry to DS (4-21 s),
# deposit (23 s), back to PS2 (26-43 s), grasp load2 (46 s), carry to DS
# (48-65 s), stack it on load1 (69.5 s).
#
# Why the phases appear in the paper's order:
# - Scaling (about 6-9 s): the first carry heads towards BS1's side while
#   the operator steps 1 m towards the oncoming load. Her approach drives f
#   down to f_min and the leader slows the task down along the path; she
#   steps back, and the leader catches up (bounded by scaling.max_rate and
#   max_accel).
# - Impedance (about 58-69 s): at 53 s she walks from BS1 to BS2, across
#   the last carry (w2 -> DS) right in front of the load. She sets off more
#   than 7 m away, so her acceleration does not trip the safety layer early;
#   the crossing does. The load cannot back away along the path (no reverse
, thede