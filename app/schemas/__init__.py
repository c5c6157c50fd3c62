"""Pydantic models of the HTTP API: unit-suffixed fields, descriptions with units, examples."""
