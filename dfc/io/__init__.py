"""Importers: other tools' architecture files -> dfc YAML."""
