"""Studies of many models: variants, sweeps, Monte Carlo, sensitivities, and models against measurements.

Built on the `api` layer (a study is many models); the CLI renders its results. Imports nothing here,
so `sus modes` never loads it.
"""
