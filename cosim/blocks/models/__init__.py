"""Nominal plant models that controllers carry (mechanics, affine nonlinear systems)."""
