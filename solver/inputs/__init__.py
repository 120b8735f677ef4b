"""What drives the vehicle: track deviations and the control laws of the secondary dampers."""
