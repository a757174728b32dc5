"""quadmanip_sim: the truth model of the bench and the simulator node.

Pure core (no rclpy): ``params`` (PlantParams, config/plant.yaml), ``payload``,
``dynamics`` (full rigid multibody model), ``integrator`` (RK4), ``plant``
(state, actuator limits, pick/place, observation) and ``simulation`` (the
lockstep time rule). Only ``simulator_node.py`` imports rclpy.
"""
