"""Curriculum terrains: generation, storage, measurement and previews."""
