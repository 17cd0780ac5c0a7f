"""preplan."""
