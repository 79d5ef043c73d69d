"""Systems as data and the one runner (model.py, runner.py, TOML files), and one package per
seed system (palexo/, knee/, transp/): each its system, host, measures, timing, recording,
fault reactions and scenarios, listed in its catalog.py (seeds.py names them)."""
