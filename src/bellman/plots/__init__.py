"""Figures: value grids, learning curves, error plots. Plotting never computes a result."""
