"""The Python backend (printer, context; templates in templates/python/)."""
