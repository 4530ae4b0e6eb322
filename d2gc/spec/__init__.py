"""Input models: the design parameters, body measurements, their loaders and schemas."""
