"""Jinja2 templates (installed as derive.templates): layout only, no maths."""
