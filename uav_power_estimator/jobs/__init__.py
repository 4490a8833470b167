"""
The jobs the command line runs, each a function a library user can call too.

Replay, fit, fleet, plots, the curve CSV, the parameter reference, a flight log as a bag.
"""
