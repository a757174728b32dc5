"""What a controller believes about the vehicle: the nominal vehicle (no payload), its arm, the mixer."""
