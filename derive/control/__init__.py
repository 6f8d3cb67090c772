"""Control stage: the laws as sympy (one module per law), what every law shares
(:mod:`.law`), the registry of laws and their function specs."""
