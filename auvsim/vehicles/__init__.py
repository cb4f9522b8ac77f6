"""Vehicles: their data files (models/), hull and fin geometry, coefficient estimation from
geometry (Prestero's methods), and MJCF generation.

May import: auvsim.physics and the base modules (auvsim.errors, auvsim.jsonio, auvsim.outputs).
"""
