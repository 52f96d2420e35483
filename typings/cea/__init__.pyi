# Stand-in for the stub the cea wheel ships, which is not valid Python (cea/lib/libcea.pyi: a
# parameter without a default after defaulted ones) and stops mypy. aga-studio uses cea only in
# aga_studio/physics/gas/equilibrium.py; its names are untyped here.
from typing import Any

def __getattr__(name: str) -> Any: ...
