"""Code-generation stage: function specs lowered to Programs (one CSE), then every registered
backend (C, Python, CasADi) prints them."""
