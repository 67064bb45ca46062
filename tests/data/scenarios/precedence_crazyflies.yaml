# Precedence test in Crazyswarm2 format: robots > robot_types > all.
fileversion: 3
robots:
  a:
    enabled: true
    initial_position: [0.0, 0.0, 0.0]
    type: light
    derg_vehicle: {mass: 0.030}          # robot level wins over type and all
  b:
    initial_position: [1.0, 0.0, 0.0]  # enabled comes from the type
    type: light
  c:
    enabled: false
    type: heavy
  d:
    initial_position: [-1.0, 0.0, 0.0]
    type: heavy                         # heavy type is disabled, robot re-enables
    enabled: true
  e:
    initial_position: [0.0, 1.0, 0.0]
    type: heavy                         # disabled by its type
robot_types:
  light:
    enabled: true
    derg_vehicle: {mass: 0.028}
  heavy:
    enabled: false
    derg_vehicle: {mass: 0.034}
all:
  enabled: false
  derg_vehicle: {mass: 0.027, f_max: 0.16}
  firmware_params:
    stabilizer: {controller: 2}
