"""The C backend (printer, context; templates in templates/c/)."""
