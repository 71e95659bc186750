"""The paths of the API: each module places operations or pages on paths."""
