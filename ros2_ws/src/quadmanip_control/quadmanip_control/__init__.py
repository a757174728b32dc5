"""quadmanip_control: the paper's controllers (FBL, DFLC, FMRLC), the fuzzy
engine, the control mixer, quintic trajectories and scenarios.

Core modules import no rclpy; only the ``*_node.py`` modules do.
"""
