"""The paper's 2D reduced-order model of the hopping mechanism (dimensionless).

Units: length A (recoil amplitude), time 1/omega, velocity A omega, Gamma = A omega^2 / g.
This package never imports hopper_mj.
"""
