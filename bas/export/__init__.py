"""Exporters: they read frame states and never call back into the simulation."""
