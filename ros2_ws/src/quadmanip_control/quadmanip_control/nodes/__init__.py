"""The controller and trajectory nodes: thin shells converting messages and parameters for the cores."""
