# derg gamepad mapping (GLFW standard gamepad layout = Xbox controller).
# Axes: 0 left x, 1 left y (down = +1), 2 right x, 3 right y (down = +1), 4 LT, 5 RT.
# Buttons: 0 A, 1 B, 2 X, 3 Y, 4 LB, 5 RB, 6 Back, 7 Start, 8 Guide, 9 LS, 10 RS,
#          11 up, 12 right, 13 down, 14 left.
# Each motion: axis index (-1 disables), sign (+1/-1), max_speed (m/s at full deflection),
# deadband (m/s of output ignored around the centre). Motions are camera-relative: forward is
# the camera's view direction on the floor.
# Buttons: guard none (fires on press), hold (fires after `hold` s held) or double (second press
# within `window` s), against accidental presses.
# A Crazyswarm2 teleop.yaml also loads (derg gui --gamepad teleop.yaml).
version: 1
axes:
  forward: {axis: 1, sign: -1, max_speed: 0.5, deadband: 0.05}
  right:   {axis: 0, sign: 1,  max_speed: 0.5, deadband: 0.05}
  up:      {axis: 3, sign: -1, max_speed: 0.4, deadband: 0.05}
buttons:
  next_drone:     {button: 5, guard: none}                 # RB
  previous_drone: {button: 4, guard: none}                 # LB
  take_off:       {button: 7, guard: hold, hold: 1.0}      # Start, hold 1 s
  land:           {button: 6, guard: hold, hold: 1.0}      # Back, hold 1 s
  emergency_stop: {button: 1, guard: double, window: 0.5}  # B, press twice
take_off_height: 1.0   # m above the floor
land_height: 0.0       # m above the floor (the governor keeps the drone clear of it)
