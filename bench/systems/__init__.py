"""Systems as data: the description (model.py), the one runner (runner.py), TOML files."""
