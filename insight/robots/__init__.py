"""Robot backends behind one environment interface (sim by default, xArm for hardware)."""
