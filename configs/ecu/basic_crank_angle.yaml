# Basic ECU for the crank-angle engine: the basic torque demand plus an air path whose base
# calibration comes from the virtual bench (vcal engine sweep ... --export-ecu).
include: basic.yaml
air_path:
  include: basic_air_path.yaml
