"""MuJoCo 3D model of the vibration-driven hopper (SI units)."""

__version__ = "0.1.0"
