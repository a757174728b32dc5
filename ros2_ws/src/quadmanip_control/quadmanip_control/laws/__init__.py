"""The control laws behind the ``Controller`` interface: FBL, DFLC, FMRLC, and their registry by name."""
