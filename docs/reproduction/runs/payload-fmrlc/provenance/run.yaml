scenario: payload
controller: fmrlc
law: fmrlc
controller_command: ''
mode: lockstep
duration_s: 60.0
command_line: /work/main/ros2_ws/build/quadmanip_bringup/quadmanip_bringup/cli.py
  reproduce --out /tmp/repro
version: f4631db
ros_distro: jazzy
created: '2026-12-16T20:08:23+00:00'
sources:
  scenario.yaml: /work/main/ros2_ws/install/quadmanip_control/share/quadmanip_control/config/scenarios/payload.yaml
  controller.yaml: /work/main/ros2_ws/install/quadmanip_control/share/quadmanip_control/config/fmrlc.yaml
  controller-2.yaml: /work/main/ros2_ws/install/quadmanip_control/share/quadmanip_control/config/dflc.yaml
  plant.yaml: /work/main/ros2_ws/install/quadmanip_sim/share/quadmanip_sim/config/plant.yaml
  nominal_vehicle.yaml: /work/main/ros2_ws/install/quadmanip_control/share/quadmanip_control/config/nominal_vehicle.yaml
