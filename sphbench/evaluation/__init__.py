"""Scoring a run: metrics and verdicts, convergence ladders, impact clocks and types, free surfaces, null
predictions, and other codes' runs read as results.
"""
