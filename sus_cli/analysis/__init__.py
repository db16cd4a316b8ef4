"""Analyses of a linearised model: modes, signals, frequency response, thermal noise, state space."""
