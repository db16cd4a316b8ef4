"""Renderers: JSON contracts, rich tables, plots, 3-D pictures, state-space files, one atomic writer."""
