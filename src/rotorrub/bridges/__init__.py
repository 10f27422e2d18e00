"""Bridges to other rotordynamics codes (optional extras): :mod:`.ross` for ROSS."""
