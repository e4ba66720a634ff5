"""engine_sim — the library behind vcal: models, co-simulation and results."""
