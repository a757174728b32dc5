"""What the vehicle is asked to do: quintic trajectories per channel and scenarios (trajectories plus events)."""
